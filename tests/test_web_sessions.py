"""The classroom's session table (explorer.web.sessions): limits, idle timeout, teacher mode, one state per page.

Pure: no trame, no VTK, no browser; time is a fake clock.
"""

import pytest

from explorer.app.state import AppState
from explorer.web.sessions import ClassFull, Sessions


class Clock:
    def __init__(self):
        self.t = 1000.0

    def __call__(self):
        return self.t


def table(**kw):
    clock = Clock()
    kw.setdefault("idle_timeout", 600.0)
    kw.setdefault("grace", 30.0)
    return Sessions(AppState(), clock=clock, **kw), clock


def test_ids_are_random_lowercase_hex_and_distinct():
    s, _ = table()
    ids = {s.open().id for _ in range(20)}
    assert len(ids) == 20
    assert all(len(i) == 32 and i == i.lower() and int(i, 16) >= 0 for i in ids)


def test_the_session_after_the_limit_is_refused_with_a_message_and_room_comes_back_on_close():
    s, _ = table(max_sessions=2)
    a, b = s.open(), s.open()
    assert not s.has_room()
    with pytest.raises(ClassFull, match="full: 2 of 2"):
        s.open()
    assert len(s) == 2
    s.close(a.id)
    assert s.has_room() and s.open().id not in (a.id, b.id)


def test_teacher_pages_do_not_count_against_the_limit():
    s, _ = table(max_sessions=1, follow=True)
    s.open()
    assert not s.has_room() and s.has_room(s.teacher_token)
    t = s.open(s.teacher_token)
    assert t.teacher and s.students == 1
    with pytest.raises(ClassFull):
        s.open("not the token")


def test_a_silent_session_is_freed_after_the_idle_timeout_and_not_before():
    s, clock = table()
    a = s.open()
    s.connected(a.id)
    clock.t += 599
    assert s.expired() == []
    s.seen(a.id)
    clock.t += 599
    assert s.expired() == []  # heard from 599 s ago
    clock.t += 2
    assert [x.id for x in s.expired()] == [a.id]


def test_a_page_gone_is_freed_after_the_grace_and_a_reconnect_within_it_keeps_it():
    s, clock = table()
    a, never = s.open(), s.open()
    s.connected(a.id)
    s.disconnected(a.id)
    clock.t += 20
    s.connected(a.id)  # a reload within the grace
    clock.t += 20
    assert [x.id for x in s.expired()] == [never.id]  # never connected: freed after the grace
    s.disconnected(a.id)
    clock.t += 31
    assert {x.id for x in s.expired()} == {a.id, never.id}


def test_closing_drops_what_the_server_kept_for_the_session():
    s, _ = table()
    a = s.open()
    a.data["page"] = object()
    assert s.close(a.id) is a and a.data == {} and s.get(a.id) is None and s.close(a.id) is None


def test_one_state_per_session_a_change_moves_only_its_own():
    s, _ = table()
    a, b = s.open(), s.open()
    moved = s.change(a.id, a.state.with_scene(amplitude=0.02))
    assert moved == [a]
    assert a.state.scene.amplitude == 0.02 and b.state == AppState() and s.start == AppState()
    with pytest.raises(ValueError):
        s.change(b.id, "not a state")


def test_students_follow_the_teacher_detach_by_changing_and_attach_again():
    s, clock = table(follow=True)
    teacher = s.open(s.teacher_token)
    a, b = s.open(), s.open()
    assert a.following and b.following and not teacher.following
    lesson = teacher.state.with_scene(technique="emboss")
    moved = s.change(teacher.id, lesson)
    assert set(m.id for m in moved) == {teacher.id, a.id, b.id}
    assert a.state == lesson == b.state
    mine = a.state.with_scene(amplitude=0.03)
    assert s.change(a.id, mine) == [a] and not a.following  # a student's own move detaches
    later = lesson.with_scene(technique="normal-map")
    s.change(teacher.id, later)
    assert a.state == mine and b.state == later  # the detached student keeps exploring
    assert s.follow(a.id, True) == [a] and a.state == later and a.following
    late = s.open()
    assert late.state == later  # a student joining late starts at the lesson
    assert s.follow(teacher.id, True) == []  # the teacher follows no one


def test_without_teacher_mode_no_one_follows_and_there_is_no_token():
    s, _ = table()
    a = s.open("anything")
    assert s.teacher_token is None and not a.teacher and not a.following
    assert s.follow(a.id, True) == [] and not a.following


def test_a_follower_watching_is_not_idle_but_a_detached_one_is():
    s, clock = table(follow=True)
    a, b = s.open(), s.open()
    s.connected(a.id)
    s.connected(b.id)
    s.change(b.id, b.state.with_scene(amplitude=0.02))  # b detaches
    clock.t += 601
    assert [x.id for x in s.expired()] == [b.id]


def test_bad_limits_are_refused():
    with pytest.raises(ValueError, match="at least 1"):
        Sessions(AppState(), max_sessions=0)
    with pytest.raises(ValueError):
        Sessions(AppState(), idle_timeout=0)
