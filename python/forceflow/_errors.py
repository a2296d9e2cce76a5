"""The exceptions of forceflow: one hierarchy under :class:`ForceflowError`.

Outcomes of the analysis ("outside U_G", "no equilibrium", "undetermined") are values, never
exceptions; these are raised only for input the crate cannot use, and for internal failures.
"""


class ForceflowError(Exception):
    """The base of every forceflow exception."""


class InvalidInputError(ForceflowError, ValueError):
    """Input the crate cannot use: a NaN, a wrong shape or count, an unknown name or option."""


class UrdfError(InvalidInputError):
    """A URDF document that cannot be read as a hand, or a joint name that does not fit it."""


class MeshError(InvalidInputError):
    """A mesh file or mesh array that cannot be used."""


class PenetrationError(InvalidInputError):
    """At the given joint angles a link (or the palm) is inside the object deeper than the
    contact tolerance."""


class TooLargeError(InvalidInputError):
    """An input past a documented size limit, refused before memory is spent on it."""


class FileError(ForceflowError, OSError):
    """An input file that cannot be read: an I/O error (the message names the file)."""


class MissingFileError(FileError, FileNotFoundError):
    """An input file (a URDF, a mesh, a joint state) that does not exist."""


class MeshFileNotFoundError(MeshError, FileNotFoundError):
    """A mesh file (given, or named by a URDF) that does not exist."""


class NumericalError(ForceflowError, ArithmeticError):
    """A computation came out NaN where a number was required; the message names where."""


class InternalError(ForceflowError):
    """A bug in forceflow (a Rust panic, caught before it reached Python)."""
