"""Test helper: one step of a lesson by name."""

from explorer.lesson import find


def one_step(lesson_name: str, step_name: str):
    lesson = find(lesson_name)()
    step = next(s for s in lesson.steps() if s.name == step_name)
    return lesson, step
