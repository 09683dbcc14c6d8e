"""One error family: everything the pipeline refuses is a ConversionError.

The CLI prints ``str(error)`` as one line and exits 1 (3 for a failed verification).
"""


class ConversionError(Exception):
    """Base of every error the tool reports to a user as one line."""

    exit_code = 1


class InputError(ConversionError):
    """The input file cannot be read (missing, a directory, binary, unreadable)."""


class XacroError(ConversionError):
    """xacro expansion failed, or a package could not be resolved."""


class URDFError(ConversionError):
    """The URDF is malformed: bad XML, bad numbers, broken references."""


class ChainError(ConversionError):
    """The requested chain does not exist or cannot be converted."""


class MimicOffChainError(ChainError):
    """A mimic joint on the chain follows a master off it: the row would have no free variable."""


class DHError(ConversionError):
    """The DH solver cannot represent the chain."""


class VerificationError(ConversionError):
    """The DH model's forward kinematics differs from the URDF's beyond the tolerance."""

    exit_code = 3


class OutputError(ConversionError):
    """An output file cannot be written."""


class SpecialFileError(InputError):
    """The input is not a regular file (a FIFO, socket or device): refused, never read."""


class LimitError(InputError):
    """The input, or its xacro expansion, is larger or takes longer than the set limits."""


class UnsafeXMLError(URDFError):
    """The XML declares a DTD or entities: refused before any parser sees it."""


class XacroSandboxError(XacroError):
    """A xacro expression reached for something outside the expression sandbox."""


class SandboxFileError(XacroSandboxError):
    """A description tried to read a file (or use a package) outside the folders it may read."""


class SandboxEnvError(XacroSandboxError):
    """A description asked for an environment variable that ``--allow-env`` does not name."""


class CalibrationError(ConversionError):
    """A calibration that cannot be trusted: too few or badly spread poses, no convergence, a
    residual far above the noise (a wrong chain, unit or column)."""
