"""The scripted lessons, shipped as ``explorer._lessons`` (see :func:`explorer.lesson.runner.lessons_dir`).

Each ``lNN_name.py`` defines one Lesson subclass; the runner loads the files by path, not as this package.
"""
