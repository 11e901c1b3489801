"""``bump-explorer serve``: the explorer in every student's browser, on trame.

:mod:`~explorer.web.sessions` keeps one state per page (limits, idle timeout, teacher
mode; pure), :mod:`~explorer.web.view` turns a state into what a page shows (the 3D
scene for vtk.js, the CPU image, legend and readout), :mod:`~explorer.web.page` is the
page (a trame app per session: layout, widgets, events) and :mod:`~explorer.web.server`
the classroom server that holds them. Nothing here imports trame or VTK at import time
but the page and the server.
"""
