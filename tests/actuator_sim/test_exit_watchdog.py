"""A node whose teardown hangs holding the GIL still exits with its own code, and says why
(actuator_sim.ros.exit_watchdog, ros_main's teardown watchdog); a clean stop is not touched by it."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap

import pytest

# a hang that keeps the GIL, as a call into the middleware does: usleep through ctypes.PyDLL
HANG_HOLDING_THE_GIL = "import ctypes; ctypes.PyDLL(None).usleep(60_000_000)"


def _python(code: str, **kw) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", textwrap.dedent(code)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"}, **kw)


@pytest.mark.parametrize("code", [0, 3])
def test_armed_timers_exit_with_the_code_while_the_gil_is_held(code):
    p = _python(f"""
        from actuator_sim.ros import exit_watchdog
        assert exit_watchdog.arm(0.3, {code}, "worker: teardown hung")
        {HANG_HOLDING_THE_GIL}
        print("not reached")
    """)
    out, err = p.communicate(timeout=30)
    assert p.returncode == code
    assert "worker: teardown hung" in err and "not reached" not in out


def test_a_process_that_ends_first_is_not_touched():
    p = _python("""
        from actuator_sim.ros import exit_watchdog
        assert exit_watchdog.arm(0.5, 7, "worker: teardown hung")
        print("done")
    """)
    out, err = p.communicate(timeout=30)
    assert (p.returncode, out.strip(), "teardown hung" in err) == (0, "done", False)


NODE = """
    import os, sys
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ["ROS_DOMAIN_ID"] = str(150 + os.getpid() % 50)
    import rclpy.node
    from actuator_sim.ros import main as ros_main

    class Node(rclpy.node.Node):
        def __init__(self):
            super().__init__("teardown_test")
            print("running", flush=True)

        def destroy_node(self):
            if {hang}:
                {hang_code}
            super().destroy_node()

    sys.exit(ros_main.run("teardown_test", Node, argv=[], teardown_s=1.0,
                          on_stop=lambda n: print("flushed", flush=True)))
"""


@pytest.mark.parametrize("hang", [False, True])
def test_sigint_exits_0_even_if_the_middleware_teardown_hangs(hang):
    rclpy = pytest.importorskip("rclpy")  # noqa: F841
    p = _python(NODE.format(hang=hang, hang_code=HANG_HOLDING_THE_GIL))
    assert p.stdout.readline().strip() == "running"
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 0, err
    assert "flushed" in out
    hung = "teardown_test: middleware teardown did not finish within 1 s" in err
    assert hung == hang
    if hang:  # and where: faulthandler's tracebacks of the threads, the hanging call among them
        assert "destroy_node" in err
