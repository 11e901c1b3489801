"""Scripted lessons: one per idea of the lecture, rendered headless or stepped through live.

A lesson is a small class in ``lessons/lNN_name.py`` whose ``story()`` sets the scene
step by step and takes named snapshots (see :mod:`explorer.lesson.base`)::

    class NewNormal(Lesson):
        name, title, slide = "new-normal", "The new normal N' = N + D", "Bump Mapping"

        def story(self):
            self.set(surface="sphere", height="brick")
            self.snap("mistake", wrong(cpu(mistake=True), "unit N + D"), right(cpu(), "(Ou x Ov) + D"),
                      formula=r"$N' = O_u \\times O_v + D$", caption="...")

Headless: :func:`run_lessons` (``bump-explorer lesson run NAME|all --out DIR``).
Live (the app's n / b keys): :func:`load` a lesson and walk ``lesson.steps()``; each
:class:`Step` carries the ``scene`` to show, the ``probe`` (u, v) and the ``text`` for
the on-screen caption. :class:`Stepper` does the walking.

This package imports no VTK: only the VTK panels do, lazily.
"""

from .base import Lesson, LiveView, Panel, Step, cpu, equations, error, picture, pixels, plot, right, table, vtk, wrong
from .runner import discover, find, lessons_dir, render_lesson, run_lessons


def load(name: str) -> Lesson:
    """A fresh instance of the lesson called ``name`` (name, number or NN-name)."""
    return find(name)()


class Stepper:
    """Walks a lesson's steps for a live view: ``next()`` / ``previous()`` return the new current step.

    Parameters
    ----------
    lesson : Lesson or str
    """

    def __init__(self, lesson):
        self.lesson = load(lesson) if isinstance(lesson, str) else lesson
        self.steps = self.lesson.steps()
        self.index = 0

    @property
    def current(self) -> Step:
        return self.steps[self.index]

    def next(self) -> Step:
        self.index = min(self.index + 1, len(self.steps) - 1)
        return self.current

    def previous(self) -> Step:
        self.index = max(self.index - 1, 0)
        return self.current

    def caption(self) -> str:
        """On-screen caption of the current step: lesson title, position, caption and formula."""
        s = self.current
        return f"{self.lesson.number}. {self.lesson.title}  [{self.index + 1}/{len(self.steps)} {s.name}]\n{s.text}"

    def live_caption(self, probe=None) -> str:
        """The live app's caption: title and position, the caption written for the live view
        (:attr:`Step.live_caption`), the step's numbers at ``probe`` (default: the step's; see
        :class:`~explorer.lesson.base.LiveView`) and the formula as one ``$...$`` line, typeset by the app."""
        s = self.current
        head = f"{self.lesson.number}. {self.lesson.title}  [{self.index + 1}/{len(self.steps)} {s.name}]"
        f = s.formula.strip()
        formula = f if f.startswith("$") and f.endswith("$") and f.count("$") == 2 else s.plain_formula
        v = s.shown
        numbers = "\n".join(v.numbers(v.scene, s.probe if probe is None else probe)) if v.numbers else ""
        return "\n".join(x for x in (head, s.live_caption, numbers, formula) if x)

    @property
    def at_end(self) -> bool:
        return self.index == len(self.steps) - 1


__all__ = ["Lesson", "LiveView", "Panel", "Step", "Stepper", "cpu", "discover", "equations", "error", "find", "lessons_dir", "load",
           "picture", "pixels", "plot", "render_lesson", "right", "run_lessons", "table", "vtk", "wrong"]
