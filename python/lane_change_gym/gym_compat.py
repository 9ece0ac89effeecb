"""Which gymnasium is importable, and the autoreset modes of vector environments.

The single environment works with gymnasium 0.29 and 1.x, or without gymnasium. The vector environment
follows gymnasium 1.1's vector API (metadata["autoreset_mode"], an AutoresetMode), so it refuses an older
gymnasium: its vector wrappers would read that environment wrongly or not at all.
"""
import enum
import re

MIN_VECTOR_GYMNASIUM = (1, 1)  # the oldest gymnasium whose vector API LaneChangeVectorEnv follows

try:
    from gymnasium.vector import AutoresetMode  # gymnasium >= 1.1
except ImportError:  # no gymnasium, or one without autoreset modes
    class AutoresetMode(enum.Enum):
        """Stand-in for gymnasium.vector.AutoresetMode (same names, same string values)."""

        NEXT_STEP = "NextStep"
        SAME_STEP = "SameStep"
        DISABLED = "Disabled"


class GymnasiumVersionError(RuntimeError):
    """The importable gymnasium is too old for what was asked of it."""


def version_tuple(text):
    """(major, minor) of a version string such as '1.1.0', '0.29.1' or '1.0.0a2'; (0, 0) if unreadable."""
    match = re.match(r"\s*(\d+)\.(\d+)", str(text))
    return (int(match.group(1)), int(match.group(2))) if match else (0, 0)


def gymnasium_version():
    """The importable gymnasium's __version__ (str), or None when gymnasium cannot be imported."""
    try:
        import gymnasium
    except ImportError:
        return None
    return str(getattr(gymnasium, "__version__", "unknown"))


def vector_env_supported():
    """False when an importable gymnasium is older than MIN_VECTOR_GYMNASIUM (True without gymnasium)."""
    version = gymnasium_version()
    return version is None or version_tuple(version) >= MIN_VECTOR_GYMNASIUM


def require_vector_gymnasium():
    """Raises GymnasiumVersionError, naming the version, when an importable gymnasium is older than 1.1."""
    if not vector_env_supported():
        version = gymnasium_version()
        need = ".".join(map(str, MIN_VECTOR_GYMNASIUM))
        raise GymnasiumVersionError(
            f"LaneChangeVectorEnv needs gymnasium >= {need} (its vector API with autoreset modes); gymnasium "
            f"{version} is installed. Upgrade it (pip install 'gymnasium>={need}'), or use LaneChangeEnv, "
            f"which works with gymnasium 0.29 and later")


def autoreset_mode(value):
    """The AutoresetMode member for value: a member (gymnasium's or the stand-in), its string value
    ('NextStep', 'SameStep') or its name in any case ('next_step', 'SAME_STEP')."""
    if isinstance(value, enum.Enum):
        value = value.value
    if isinstance(value, str):
        for mode in AutoresetMode:
            if value == mode.value or value.upper() == mode.name:
                return mode
    names = ", ".join(f"AutoresetMode.{m.name} ({m.value!r})" for m in AutoresetMode)
    raise ValueError(f"autoreset_mode must be one of {names}, got {value!r}")
