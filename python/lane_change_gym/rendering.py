"""render_mode: the environments render nothing themselves, so None is the only mode.

The bridge's spec does not say whether its SUMO is sumo-gui, so the package cannot offer "human". To
watch episodes, start SUMO with launch_scripts/start_sumo.sh --gui.
"""

RENDER_MODES = []  # the render modes offered (metadata["render_modes"]); render_mode=None is always accepted


class RenderModeError(ValueError, TypeError):
    """A render_mode the environment does not offer.

    Also a TypeError, as for an environment without the argument, so that callers which try a render mode
    and retry without one on TypeError keep working (Stable-Baselines3's make_vec_env passes
    render_mode="rgb_array" to gymnasium.make that way).
    """


def check_render_mode(render_mode):
    """Returns render_mode when offered (None, or one of RENDER_MODES); RenderModeError naming them otherwise."""
    if render_mode is None or render_mode in RENDER_MODES:
        return render_mode
    accepted = ", ".join(["None", *map(repr, RENDER_MODES)])
    raise RenderModeError(
        f"render_mode {render_mode!r} is not offered (accepted: {accepted}): the environment renders nothing "
        f"itself; to watch the simulation run the bridge's SUMO as sumo-gui "
        f"(launch_scripts/start_sumo.sh --gui)")
