"""Run the explorer in a real X window for the X-tier tests; print JSON facts before and after its event loop.

Usage: python window_probe.py explore WxH | lesson NAME WxH | previews WxH | first WxH

``previews``: the explorer with its full picture made out to cost a second, so that a
camera move shows previews; the picture's size after each image update is recorded.
``first``: opened as ``bump-explorer explore`` opens it (the picture deferred on a first run);
the wall-clock time when the first picture was done is recorded.

Before the loop: one JSON line ``{"ready": ...}`` with the window size and the amplitude
slider's knob and far-end positions (VTK display pixels, y up), and a picture pixel to click with the
(u, v) it sees. After the loop ends
(``q``): one JSON line with the state and what the renderer shows: every visible arrow's
screen box (its mesh through the renderer), the 3D viewport, the caption lines' pixel
heights and the slider titles' heights, the probe, the full-screen flag and the window's size.
"""

import json
import sys
import time


def boxes_of(ren, actors):
    out = []
    for a in actors:
        if a.GetVisibility():
            b = [0.0] * 4
            a.GetBoundingBox(ren, b)
            out.append(b[3] - b[2])
    return out


def main(argv):
    from explorer.app.onscreen import label_arrow_hits
    from explorer.app.state import AppState
    from explorer.app.window import Explorer

    mode = argv[0]
    size = tuple(int(x) for x in argv[-1].split("x"))
    if mode == "lesson":
        from explorer.lesson.live import open_lesson

        ex, _ = open_lesson(argv[1], window_size=size)
    elif mode == "first":
        from explorer.render.fast.jit import first_run

        ex = Explorer(AppState(), window_size=size, defer_picture=first_run())  # as explorer.commands.explore
    else:
        ex = Explorer(AppState(), window_size=size)
    picture_at = []
    make = ex.make_first_picture

    def timed_first_picture():
        make()
        picture_at.append(time.time())

    ex.make_first_picture = timed_first_picture
    sizes = []
    if mode == "previews":
        ex.preview.measured(ex.state.scene, 1.0)
        update = ex._update_image

        def recorded(state, **kw):
            update(state, **kw)
            sizes.append(list(ex.frame.scene.size))

        ex._update_image = recorded
    amp = ex.sliders["amplitude"]
    lo, hi = ex.state.amplitude_range
    click = None
    if ex.frame is not None:  # a covered pixel of the picture a third of the way in: where a click puts the probe
        from explorer.app.view2d import pixel_uv

        w, h = ex.state.scene.size
        col, row = w // 2, h // 2
        click = {"display": ex.image_view.pixel_to_display(col, row), "uv": pixel_uv(ex.frame.raster, col, row)}
    print(json.dumps({"ready": True, "pending": ex.picture_pending, "size": size,
                      "knob": amp.display_position(ex.state.scene.effective_amplitude),
                      "far": amp.display_position(hi), "max": hi, "click": click,
                      "probe": list(ex.state.probe)}), flush=True)
    ex.show()
    final = {
        "quit": ex.screen.quit_requested,
        "amplitude": ex.state.scene.effective_amplitude,
        "max": hi,
        "glyph_boxes": ex.scene_view.glyph_screen_boxes(),
        "scene_view": ex.layout.views["scene"],
        "caption_heights": [h for h, (k, _) in zip(ex.band.heights(), ex.band.shown) if k == "text"],
        "caption_font": ex.layout.caption_font if ex.layout.caption else None,
        "slider_heights": boxes_of(ex.rens.controls, [s.label for s in ex.sliders.values()]),
        "slider_font": ex.layout.control_font,
        "errors": ex.errors,
        "picture_sizes": sizes,
        "scene_size": list(ex.state.scene.size),
        "pending": ex.picture_pending,
        "picture": ex.frame is not None,
        "picture_at": picture_at,
        "mip": ex.state.scene.mip, "error_map": ex.state.error_map, "mistake": ex.state.scene.mistake,
        "glyph_scale": ex.glyph_scale, "legend": [t for t, _ in ex.legend_lines],
        "label_arrow_hits": label_arrow_hits(ex.scene_view.label_boxes, ex.scene_view.arrow_segments),
        "caption": ex.state.caption,
        "probe": list(ex.state.probe),
        "fullscreen": ex.screen.fullscreen,
        "window_size": list(ex.render_window.GetSize()),
        "layout_size": list(ex.layout.size),
    }
    print(json.dumps(final), flush=True)
    ex.close()


if __name__ == "__main__":
    main(sys.argv[1:])
