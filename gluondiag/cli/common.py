"""What every ``gluondiag`` command shares: exit codes."""

EXIT_OK, EXIT_ERROR = 0, 1
