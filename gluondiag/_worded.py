"""Errors whose message names what the caller can give in the caller's own words: the Python
arguments by default, a command's flags on the command line."""

from __future__ import annotations

import re


class WordedError(ValueError):
    """A refusal written with placeholders (``{fs}``, ...) for what the caller can give.

    ``str(error)`` replaces each placeholder by the class's :attr:`NAMES` (the Python
    spelling); :meth:`worded` by any other spelling, e.g. a command's flags. Only the names in
    :attr:`NAMES` are placeholders, so a path with braces in the message is left as it is.
    """

    NAMES: dict[str, str] = {}

    def __init__(self, template: str):
        self.template = template
        super().__init__(self.worded())

    def worded(self, names: dict | None = None) -> str:
        """The message with each placeholder replaced by ``names`` (default: :attr:`NAMES`)."""
        if not self.NAMES:
            return self.template
        names = {**self.NAMES, **(names or {})}
        placeholder = re.compile(r"\{(" + "|".join(map(re.escape, self.NAMES)) + r")\}")
        return placeholder.sub(lambda match: names[match.group(1)], self.template)
