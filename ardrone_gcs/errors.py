"""One small exception tree that says whose fault an error is."""

from __future__ import annotations


class ArdroneError(Exception):
    """Base of every error this package raises on purpose."""


class InternalError(ArdroneError):
    """Our own bug: an invariant of the program does not hold."""


class UserFileError(ArdroneError):
    """A file the user wrote (plan, tag table, config, scenario) is wrong.

    ``problems`` holds one ``(line, message)`` pair per problem found, so that a checker can
    report all of them at once; ``str()`` gives them as ``path:line: message`` lines.
    """

    def __init__(self, path: str, problems: list[tuple[int | None, str]]) -> None:
        self.path = str(path)
        self.problems = list(problems) or [(None, "invalid file")]
        super().__init__("\n".join(self.lines()))

    @classmethod
    def single(cls, path: str, line: int | None, message: str) -> "UserFileError":
        """One problem at one line."""
        return cls(path, [(line, message)])

    def lines(self) -> list[str]:
        """Each problem as ``path:line: message`` (``path: message`` when the line is unknown)."""
        out = []
        for line, message in self.problems:
            where = f"{self.path}:{line}" if line is not None else self.path
            out.append(f"{where}: {message}")
        return out


class ProtocolError(ArdroneError):
    """Bad bytes from the drone (or, in the simulator, from a client)."""


class NavdataError(ProtocolError):
    """A navdata datagram that cannot be decoded."""


class ATError(ProtocolError):
    """An AT command datagram that cannot be decoded or encoded."""


class VideoError(ProtocolError):
    """A video datagram that is not a decodable UVLC picture."""


class LinkError(ArdroneError):
    """A problem with the link to the drone (sockets, silence, refused address)."""

    #: a bind that failed because the address and port are taken (EADDRINUSE)
    in_use: bool = False
