"""One explorer state per student: the session table, its limits, idle timeout and teacher mode (pure).

Every browser page that opens the explorer gets a :class:`Session`: a random id (the
secret of its websocket), its own :class:`~explorer.app.state.AppState`, and the time
it was last heard from. Nothing here is shared between sessions but the start state,
which is immutable: what one student moves never changes another's view.

Limits. At most ``max_sessions`` student sessions are open at once; one more is
refused with :class:`ClassFull`, whose message the page shows. A session is freed
(:meth:`Sessions.expired`) when its page has sent nothing for ``idle_timeout``
seconds, or has been disconnected for ``grace`` seconds (a closed tab; a reload
reconnects within the grace, or opens a new session); a connected page that follows
the teacher is watching, not idle. The teacher's sessions are not counted against the
limit.

Teacher mode (``serve --follow``). The server prints a teacher URL holding
:attr:`Sessions.teacher_token`; a page opened with it is a teacher session. Every
change a teacher makes becomes the *lesson state*; students who follow (all, when
they join) are moved to it at once. A student who changes anything detaches and
explores from there; :meth:`Sessions.follow` attaches again, back to the lesson state.
"""

from __future__ import annotations

import secrets
import time
from dataclasses import dataclass, field
from typing import Callable

from ..app.state import AppState

DEFAULT_MAX_SESSIONS = 40
DEFAULT_IDLE_TIMEOUT = 15 * 60.0  # seconds without a message from the page
DEFAULT_GRACE = 60.0  # seconds a session waits for its page to (re)connect


class ClassFull(Exception):
    """No room for another session; the message says so in one line for the page."""


@dataclass
class Session:
    """One page's explorer.

    Attributes
    ----------
    id : str
        Random, lowercase hex (the page's websocket path and secret).
    state : AppState
        What this page shows.
    teacher : bool
        Opened with the teacher token (``--follow``).
    following : bool
        Shown the lesson state (students in teacher mode, until they detach).
    last_seen : float
        Clock time of the last message from the page (or of opening).
    connected : int
        Open websockets of this session.
    disconnected_at : float or None
        When the last websocket closed (None while connected, and before the first).
    """

    id: str
    state: AppState
    teacher: bool = False
    following: bool = False
    last_seen: float = 0.0
    connected: int = 0
    disconnected_at: float | None = None
    data: dict = field(default_factory=dict)  # what the server keeps for it (its views); dropped with it


class Sessions:
    """The session table.

    Parameters
    ----------
    start : AppState
        The state every new session starts with (immutable, so sharing it shares nothing).
    max_sessions : int
        Student sessions open at once.
    idle_timeout, grace : float
        Seconds (see the module docstring).
    follow : bool
        Teacher mode: make a teacher token; students follow the lesson state.
    clock : callable
        () -> seconds (tests pass a fake one).
    """

    def __init__(self, start: AppState | None = None, max_sessions: int = DEFAULT_MAX_SESSIONS,
                 idle_timeout: float = DEFAULT_IDLE_TIMEOUT, grace: float = DEFAULT_GRACE, follow: bool = False,
                 clock: Callable[[], float] = time.monotonic):
        if int(max_sessions) < 1:
            raise ValueError(f"--max-sessions must be at least 1, got {max_sessions}")
        if not (idle_timeout > 0 and grace > 0):
            raise ValueError("the idle timeout and the grace must be positive")
        self.start = start if start is not None else AppState()
        self.max_sessions = int(max_sessions)
        self.idle_timeout = float(idle_timeout)
        self.grace = float(grace)
        self.follow_mode = bool(follow)
        self.teacher_token = secrets.token_hex(16) if follow else None
        self.lesson = self.start  # the teacher's latest state (teacher mode)
        self.clock = clock
        self._open: dict[str, Session] = {}

    # ------------------------------------------------------------ the table
    def __len__(self) -> int:
        return len(self._open)

    def __iter__(self):
        return iter(list(self._open.values()))

    @property
    def students(self) -> int:
        """Open sessions that count against the limit."""
        return sum(1 for s in self._open.values() if not s.teacher)

    def is_teacher_token(self, token) -> bool:
        return self.teacher_token is not None and isinstance(token, str) and secrets.compare_digest(
            token, self.teacher_token)

    def has_room(self, teacher_token=None) -> bool:
        """Whether :meth:`open` would succeed now."""
        return self.is_teacher_token(teacher_token) or self.students < self.max_sessions

    @property
    def full_message(self) -> str:
        """What a student who finds no room is told (one line)."""
        return (f"The class is full: {self.max_sessions} of {self.max_sessions} places are taken. "
                "Close another tab, or ask the teacher to start the server with a larger --max-sessions.")

    def open(self, teacher_token=None) -> Session:
        """A new session (a teacher's if ``teacher_token`` is the teacher token).

        Raises
        ------
        ClassFull
            ``max_sessions`` students are already here.
        """
        teacher = self.is_teacher_token(teacher_token)
        if not teacher and self.students >= self.max_sessions:
            raise ClassFull(self.full_message)
        sid = secrets.token_hex(16)  # lowercase: the trame client lowercases its websocket URL
        following = self.follow_mode and not teacher
        state = self.lesson if following or teacher else self.start
        s = Session(sid, state, teacher=teacher, following=following, last_seen=self.clock())
        self._open[sid] = s
        return s

    def get(self, sid) -> Session | None:
        return self._open.get(sid) if isinstance(sid, str) else None

    def close(self, sid) -> Session | None:
        """Forget a session (its views go with it); returns it, or None if it was not open."""
        s = self._open.pop(sid, None)
        if s is not None:
            s.data.clear()
        return s

    # ------------------------------------------------------------ liveness
    def seen(self, sid) -> None:
        """The page of ``sid`` sent something now."""
        s = self.get(sid)
        if s is not None:
            s.last_seen = self.clock()

    def connected(self, sid) -> None:
        s = self.get(sid)
        if s is not None:
            s.connected += 1
            s.disconnected_at = None
            s.last_seen = self.clock()

    def disconnected(self, sid) -> None:
        s = self.get(sid)
        if s is not None:
            s.connected = max(0, s.connected - 1)
            if s.connected == 0:
                s.disconnected_at = self.clock()

    def expired(self) -> list[Session]:
        """Sessions to free now: silent for ``idle_timeout``, or without a page for ``grace`` seconds."""
        now = self.clock()
        out = []
        for s in self._open.values():
            gone = s.disconnected_at if s.disconnected_at is not None else (None if s.connected else s.last_seen)
            watching = s.following and s.connected > 0  # a page following the teacher is in use, silently
            if (now - s.last_seen >= self.idle_timeout and not watching) or (gone is not None and now - gone >= self.grace):
                out.append(s)
        return out

    # ------------------------------------------------------------ changes and teacher mode
    def change(self, sid, new: AppState) -> list[Session]:
        """``sid`` moved to ``new``; returns every session whose state changed (itself first).

        A following student who changes something detaches. A teacher's change becomes
        the lesson state and moves every follower to it.
        """
        s = self.get(sid)
        if s is None:
            return []
        if not isinstance(new, AppState):
            raise ValueError(f"a session's state must be an AppState, got {type(new).__name__}")
        s.state = new
        s.last_seen = self.clock()
        if not s.teacher:
            s.following = False
            return [s]
        self.lesson = new
        moved = [s]
        for other in self._open.values():
            if other is not s and other.following and other.state != new:
                other.state = new
                moved.append(other)
        return moved

    def follow(self, sid, on: bool) -> list[Session]:
        """Attach (``on``) a student to the lesson state, or detach; returns it if its state changed."""
        s = self.get(sid)
        if s is None or s.teacher or not self.follow_mode:
            return []
        s.following = bool(on)
        s.last_seen = self.clock()
        if s.following and s.state != self.lesson:
            s.state = self.lesson
            return [s]
        return []
