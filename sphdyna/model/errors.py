"""The one error type for bad input: decks, parameters, cross references."""

from __future__ import annotations


class InputError(Exception):
    """A problem in the user's input, reported as one line.

    ``str(err)`` is ``FILE:LINE: *KEYWORD field NAME: message``; parts that
    are not known are left out, so the CLI can print it as is.
    """

    def __init__(self, message, file=None, line=None, keyword=None, field=None):
        super().__init__(message)
        self.message = str(message)
        self.file = None if file is None else str(file)
        self.line = None if line is None else int(line)
        self.keyword = keyword.lstrip("*").upper() if keyword else None
        self.field = field.upper() if field else None

    def __str__(self):
        head = []
        if self.file is not None:
            head.append(self.file if self.line is None else f"{self.file}:{self.line}")
        if self.keyword:
            kw = f"*{self.keyword}"
            head.append(f"{kw} field {self.field}" if self.field else kw)
        elif self.field:
            head.append(f"field {self.field}")
        # a message spanning lines would break the one-line contract of the CLI
        msg = " ".join(self.message.split())
        return ": ".join(head + [msg])

    def __reduce__(self):
        return (InputError, (self.message, self.file, self.line, self.keyword, self.field))


class InputErrors(InputError):
    """Several problems found at once: every keyword and field a deck asks for that
    sphdyna does not model. ``problems`` are InputErrors, one line each; ``str()`` is
    the first one followed by a count, so a one-line report stays one line."""

    def __init__(self, problems):
        self.problems = list(problems)
        first = self.problems[0]
        n = len(self.problems)
        more = f" (and {n - 1} more: {n} things this deck asks for are not modelled)" \
            if n > 1 else ""
        super().__init__(first.message + more, first.file, first.line, first.keyword,
                         first.field)

    def __reduce__(self):
        return (InputErrors, (self.problems,))
