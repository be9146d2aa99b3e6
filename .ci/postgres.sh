# Sourced by .ci/run: starts a throwaway PostgreSQL cluster on loopback for the health store's
# test (GLUONDIAG_TEST_POSTGRES_URL) and stops it when CI exits. Without PostgreSQL's programs
# (from the system's packages, installed here with apt where missing) the test skips.
postgres_bin() {
    local found
    found=$(command -v initdb || ls -d /usr/lib/postgresql/*/bin/initdb 2>/dev/null | tail -n 1)
    [ -n "$found" ] && dirname "$(readlink -f "$found")"
}

start_postgres() {
    local bin dir port as=()
    bin=$(postgres_bin) || { command -v apt-get >/dev/null \
        && apt-get install -y -q postgresql >/dev/null 2>&1 && bin=$(postgres_bin); } \
        || { echo "CI: PostgreSQL not installed: its store test will skip"; return 0; }
    dir=$(mktemp -d)
    # (as root, as the postgres user, from a directory of its own)
    if [ "$(id -u)" = 0 ]; then chown postgres "$dir" && as=(runuser -u postgres -- env -C "$dir"); fi
    port=$(python -c "import socket; s = socket.socket(); s.bind(('127.0.0.1', 0)); print(s.getsockname()[1])")
    if "${as[@]}" "$bin/initdb" -D "$dir/db" -A trust -U gluon >/dev/null \
        && "${as[@]}" "$bin/pg_ctl" -D "$dir/db" -w -l "$dir/log" \
            -o "-p $port -k $dir -c listen_addresses=127.0.0.1" start >/dev/null; then
        export GLUONDIAG_TEST_POSTGRES_URL="postgresql+psycopg://gluon@127.0.0.1:$port/postgres"
        trap "$(printf '%q ' "${as[@]}" "$bin/pg_ctl" -D "$dir/db" -m fast stop) >/dev/null; \
rm -rf $(printf %q "$dir")" EXIT
    else
        echo "CI: PostgreSQL did not start (see $dir/log): its store test will skip"
    fi
}
