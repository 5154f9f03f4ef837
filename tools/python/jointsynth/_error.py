"""jointsynth.Error: bad input (a file, a field, an argument), as the CLI reports it."""
from __future__ import annotations


class Error(ValueError):
    """Bad user input, like the CLI's one-line errors (``file:line: field: message``).

    Attributes: ``file`` (as given; "" when the error is about an argument), ``line`` (1-based; 0
    when the format has no lines or the error is about an argument), ``field`` (a dotted key path,
    an argument name or a column; may be ""), ``message`` (what was found and what was expected).
    ``str(error)`` is the CLI's line.
    """

    def __init__(self, text: str, file: str = "", line: int = 0, field: str = "", message: str = ""):
        super().__init__(text)
        self.file = file
        self.line = line
        self.field = field
        self.message = message or text

    @classmethod
    def of(cls, file: str = "", line: int = 0, field: str = "", message: str = "") -> "Error":
        """An Error whose text is built as the CLI builds it (empty parts left out)."""
        text = str(file)
        if line > 0:
            text += f":{line}"
        for part in (field, message):
            if part:
                text = f"{text}: {part}" if text else part
        return cls(text, str(file), line, field, message)
