"""Asking an X11 window manager for full screen (EWMH ``_NET_WM_STATE_FULLSCREEN``), through libX11 by ctypes.

A window manager that follows the Extended Window Manager Hints names itself by a
``_NET_SUPPORTING_WM_CHECK`` window on the root window; such a manager puts a window in
full screen (over its own frame and panels) when a client sends the root window a
``_NET_WM_STATE`` client message naming ``_NET_WM_STATE_FULLSCREEN``, and gives the window
its old size and place back when the state is removed. Without such a manager (a bare X
server) :func:`request_fullscreen` does nothing and says so: the caller moves and sizes
the window itself. The requests go over a connection of their own, never VTK's.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys

_NET_WM_STATE_REMOVE, _NET_WM_STATE_ADD = 0, 1
_CLIENT_MESSAGE = 33
_SUBSTRUCTURE_MASK = (1 << 19) | (1 << 20)  # SubstructureNotifyMask | SubstructureRedirectMask
_XA_WINDOW = 33


class _ClientMessage(ctypes.Structure):
    _fields_ = [("type", ctypes.c_int), ("serial", ctypes.c_ulong), ("send_event", ctypes.c_int),
                ("display", ctypes.c_void_p), ("window", ctypes.c_ulong), ("message_type", ctypes.c_ulong),
                ("format", ctypes.c_int), ("data", ctypes.c_long * 5)]


class _Event(ctypes.Union):
    _fields_ = [("xclient", _ClientMessage), ("pad", ctypes.c_long * 24)]


def _libx11(need_display: bool = True):
    if sys.platform in ("win32", "darwin") or (need_display and not os.environ.get("DISPLAY")):
        return None
    name = ctypes.util.find_library("X11")
    if name is None:
        return None
    try:
        x = ctypes.CDLL(name)
    except OSError:
        return None
    x.XOpenDisplay.restype = ctypes.c_void_p
    x.XOpenDisplay.argtypes = [ctypes.c_char_p]
    x.XCloseDisplay.argtypes = [ctypes.c_void_p]
    x.XDefaultRootWindow.restype = ctypes.c_ulong
    x.XDefaultRootWindow.argtypes = [ctypes.c_void_p]
    x.XInternAtom.restype = ctypes.c_ulong
    x.XInternAtom.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int]
    x.XGetWindowProperty.argtypes = [ctypes.c_void_p, ctypes.c_ulong, ctypes.c_ulong, ctypes.c_long, ctypes.c_long,
                                     ctypes.c_int, ctypes.c_ulong, ctypes.POINTER(ctypes.c_ulong),
                                     ctypes.POINTER(ctypes.c_int), ctypes.POINTER(ctypes.c_ulong),
                                     ctypes.POINTER(ctypes.c_ulong), ctypes.POINTER(ctypes.c_void_p)]
    x.XFree.argtypes = [ctypes.c_void_p]
    x.XSendEvent.argtypes = [ctypes.c_void_p, ctypes.c_ulong, ctypes.c_int, ctypes.c_long, ctypes.POINTER(_Event)]
    x.XFlush.argtypes = [ctypes.c_void_p]
    return x


def _wm_check(x, display, root) -> bool:
    """Whether the root window names an EWMH window manager (``_NET_SUPPORTING_WM_CHECK`` holds a window)."""
    atom = x.XInternAtom(display, b"_NET_SUPPORTING_WM_CHECK", 1)
    if not atom:
        return False
    kind, fmt, n, after = ctypes.c_ulong(), ctypes.c_int(), ctypes.c_ulong(), ctypes.c_ulong()
    data = ctypes.c_void_p()
    status = x.XGetWindowProperty(display, root, atom, 0, 1, 0, _XA_WINDOW, ctypes.byref(kind), ctypes.byref(fmt),
                                  ctypes.byref(n), ctypes.byref(after), ctypes.byref(data))
    try:
        return status == 0 and n.value == 1 and fmt.value == 32 and bool(data.value) \
            and ctypes.cast(data, ctypes.POINTER(ctypes.c_ulong))[0] != 0
    finally:
        if data.value:
            x.XFree(data)


def display_reachable() -> bool | None:
    """Whether VTK's X window can open: an X display that answers (None: not X11 here, a Wayland session,
    or no libX11 to ask)."""
    if sys.platform in ("win32", "darwin") or (os.environ.get("WAYLAND_DISPLAY") and not os.environ.get("DISPLAY")):
        return None
    x = _libx11(need_display=False)
    if x is None:
        return None
    display = x.XOpenDisplay(None)
    if not display:
        return False
    x.XCloseDisplay(display)
    return True


def window_manager_running() -> bool:
    """Whether the display's root window names an EWMH window manager."""
    x = _libx11()
    display = None if x is None else x.XOpenDisplay(None)
    if not display:
        return False
    try:
        return _wm_check(x, display, x.XDefaultRootWindow(display))
    finally:
        x.XCloseDisplay(display)


def window_id(render_window) -> int | None:
    """The X window id of a VTK render window (its ``GetGenericWindowId``, a SWIG pointer string), or None."""
    try:
        text = str(render_window.GetGenericWindowId())
        return int(text.strip("_").split("_")[0], 16) or None
    except (AttributeError, ValueError, IndexError):
        return None


def request_fullscreen(window: int | None, on: bool) -> bool:
    """Ask the window manager to put X window ``window`` in full screen (``on``) or take it out.

    Returns True when a request was sent (an EWMH window manager runs), False when there is no
    such manager, no libX11 or no display: then nothing was done.
    """
    if not window:
        return False
    x = _libx11()
    if x is None:
        return False
    display = x.XOpenDisplay(None)
    if not display:
        return False
    try:
        root = x.XDefaultRootWindow(display)
        if not _wm_check(x, display, root):
            return False
        event = _Event()
        m = event.xclient
        m.type, m.send_event, m.window, m.format = _CLIENT_MESSAGE, 1, window, 32
        m.message_type = x.XInternAtom(display, b"_NET_WM_STATE", 0)
        m.data[0] = _NET_WM_STATE_ADD if on else _NET_WM_STATE_REMOVE
        m.data[1] = x.XInternAtom(display, b"_NET_WM_STATE_FULLSCREEN", 0)
        m.data[3] = 1  # the request comes from an application
        x.XSendEvent(display, root, 0, _SUBSTRUCTURE_MASK, ctypes.byref(event))
        x.XFlush(display)
        return True
    finally:
        x.XCloseDisplay(display)
