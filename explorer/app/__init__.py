"""The classroom desktop app: the VTK scene with its glyphs beside the live CPU image.

:mod:`explorer.app.state` (the one state), :mod:`~explorer.app.layers` (what each layer
reads), :mod:`~explorer.app.layout` (where everything goes), :mod:`~explorer.app.sizes` (every
size), :mod:`~explorer.app.colours`, :mod:`~explorer.app.typeset` (the font, measuring and wrapping
text), :mod:`~explorer.app.formulas` (what the legend and readout say),
:mod:`~explorer.app.onscreen` (arrows and labels kept in view), :mod:`~explorer.app.keymap` (key ->
state change) and :mod:`~explorer.app.widget_specs` (what each widget is and changes) are pure
Python. The VTK parts import VTK and PyVista only when used: :mod:`~explorer.app.view3d` and
:mod:`~explorer.app.view2d` (the two views), :mod:`~explorer.app.side_panel` (caption band,
legend, readout, notice), :mod:`~explorer.app.help_overlay`, :mod:`~explorer.app.vtk_widgets`
(the strip), :mod:`~explorer.app.events` (events and the camera
sync) and :mod:`~explorer.app.window` (the composition).

Snapshot API (for lessons)
--------------------------
::

    snapshot(state_or_scene=None, probe_uv=None, window_size=(800, 400), panes="both",
             caption=None, side=True, **toggles) -> np.ndarray  # uint8 (H, W, 3)

builds the window off screen (no widgets), shows ``state_or_scene`` (a
:class:`~explorer.scene.Scene` or an :class:`~explorer.app.state.AppState`) with the
probe at ``probe_uv`` (default: the surface's default probe), and returns the
screenshot. ``panes`` is ``"both"`` (3D scene and CPU image), ``"scene"`` or
``"image"``; a pane not shown computes nothing. ``caption`` is drawn at the top of
the text column, which also holds the legend and the probe readout (``side=False``
drops the column). ``toggles`` are :class:`AppState` fields: ``glyphs``, ``field``,
``displaced``, ``texture``, ``error_map``, ``help``. The picture is deterministic
for a fixed window size on one Mesa version. For a live window with lesson
captions use :class:`~explorer.app.window.Explorer` and its ``set_caption(text)``
and ``on_step(callback)``.
"""

from __future__ import annotations

from .state import AppState

__all__ = ["AppState", "snapshot", "Explorer"]


def snapshot(state_or_scene=None, probe_uv=None, window_size=(800, 400), panes: str = "both",
             caption: str | None = None, side: bool = True, sizes=None, **toggles):
    """Render the explorer window off screen and return it as an (H, W, 3) uint8 array.

    Parameters
    ----------
    state_or_scene : Scene or AppState, optional
    probe_uv : (float, float), optional
        Where the glyphs stand (overrides the state's probe).
    window_size : (int, int)
    panes : {"both", "scene", "image"}
    caption : str, optional
    side : bool
        Show the text column (caption, legend, readout).
    sizes : explorer.app.sizes.Sizes, optional
        Text and arrow sizes (default the desk's; :data:`explorer.app.sizes.SLIDE` for slides).
    **toggles
        AppState fields (glyphs, field, displaced, texture, error_map, help).
    """
    from .window import Explorer, as_state

    changes = dict(toggles)
    if probe_uv is not None:
        changes["probe"] = tuple(probe_uv)
    if caption is not None:
        changes["caption"] = caption
    state = as_state(state_or_scene, **changes)
    ex = Explorer(state, window_size=window_size, off_screen=True, panes=panes, controls=False, side=side, sizes=sizes)
    try:
        if ex.errors:
            raise ValueError(ex.errors[0])
        return ex.screenshot()
    finally:
        ex.close()


def __getattr__(name):
    if name == "Explorer":
        from .window import Explorer

        return Explorer
    raise AttributeError(name)
