"""A process exit that needs no Python: POSIX timers that write a line and exit with a chosen code.

Symptom: in a fresh-clone run of the test command, an ekf_node given SIGINT logged its last line
('stopped after 7000 samples') and then did not exit 0; its log held nothing more (the last CI run
on record: 'FAIL leak: ekf exits 0 on SIGINT'). Cause, as far as the evidence goes: destroying the
node's DDS entities (and with its last node the participant) while the other participants of the
graph leave at the same moment can deadlock in Fast DDS (its open issues #6193 and #6502: entity
destruction against the liveliness check of remote participants). rclpy makes those calls holding
the GIL, so a watchdog written in Python cannot run while they hang, and during interpreter
finalisation no daemon thread runs at all: the process hung until the test killed it.

:func:`arm` sets two POSIX timers (``timer_create`` with ``SIGEV_THREAD``): at expiry the C
library starts a thread that calls a C function with one argument — ``perror(message)`` first,
then ``_exit(code)``. Nothing of it takes the GIL or needs the interpreter. Safe: it is armed
only once the node has flushed everything it owns (bags closed, counts printed), and a normal
exit, which ends the process before the timers expire, disarms it. Linux (glibc) only, as the
project; :func:`arm` returns False where the timers cannot be made.
"""

from __future__ import annotations

import ctypes

_SIGEV_THREAD = 2
_CLOCK_MONOTONIC = 1


class _Sigevent(ctypes.Structure):
    """``struct sigevent`` of glibc (64 bytes) with the ``SIGEV_THREAD`` members."""
    _fields_ = [("value", ctypes.c_void_p), ("signo", ctypes.c_int), ("notify", ctypes.c_int),
                ("function", ctypes.c_void_p), ("attribute", ctypes.c_void_p), ("pad", ctypes.c_int * 8)]


class _Timespec(ctypes.Structure):
    _fields_ = [("sec", ctypes.c_long), ("nsec", ctypes.c_long)]


class _Itimerspec(ctypes.Structure):
    _fields_ = [("interval", _Timespec), ("value", _Timespec)]


_armed: list[object] = []  # the messages and timer ids, alive as long as the process


def arm(seconds: float, code: int, message: str) -> bool:
    """After ``seconds``, write ``message: Success`` to stderr (``perror``'s format) and exit the
    process with ``code``, whatever its threads do. False if the timers could not be set (the
    caller falls back to a watchdog in Python)."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        timer_create, timer_settime = libc.timer_create, libc.timer_settime
    except (OSError, AttributeError):
        return False
    timer_create.argtypes = [ctypes.c_int, ctypes.POINTER(_Sigevent), ctypes.POINTER(ctypes.c_void_p)]
    timer_settime.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(_Itimerspec), ctypes.c_void_p]
    text = ctypes.create_string_buffer(message.encode())
    # the exit 0.1 s after the line: the line is written by then (perror writes unbuffered)
    for function, argument, at in ((libc.perror, ctypes.addressof(text), seconds),
                                   (libc._exit, int(code), seconds + 0.1)):
        event = _Sigevent(value=argument, notify=_SIGEV_THREAD,
                          function=ctypes.cast(function, ctypes.c_void_p).value)
        timer = ctypes.c_void_p()
        if timer_create(_CLOCK_MONOTONIC, ctypes.byref(event), ctypes.byref(timer)) != 0:
            return False
        when = _Itimerspec(value=_Timespec(int(at), int((at - int(at)) * 1e9)))
        if timer_settime(timer, 0, ctypes.byref(when), None) != 0:
            return False
        _armed.append((text, timer))
    return True
