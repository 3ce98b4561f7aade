"""The error every user-facing layer raises for a value it cannot use (kept apart, importing
nothing, so that the command line can catch it before any layer is loaded)."""

from __future__ import annotations


class FieldError(ValueError):
    """A value that cannot be used, named by where it came from and its field; ``str()`` is
    ``"<source>: <field>: <message>"`` (empty parts left out).

    Attributes
    ----------
    file : str
        Where the value came from (a task file's name as the user gave it, ``"--out"``, ...;
        may be empty).
    where : str
        The field at fault, e.g. ``moves[0].goal`` (empty when the whole source is at fault).
    message : str
    """

    def __init__(self, file: str, where: str, message: str):
        self.file, self.where, self.message = file, where, message
        super().__init__(": ".join(p for p in (file, where, message) if p))
