"""The REPL of `ilmr-run --live`: in a real terminal (tmux: type, read the screen) and scripted.

Bounded in time; the tmux server is private to the test (its socket in the test's temporary
folder, -S) and killed at the end, so nothing is left in /tmp.
"""
import os
import shutil
import subprocess
import tempfile
import time
import unittest

ILMR_RUN = os.environ.get("ILMR_RUN", "ilmr-run")


class Tmux:
    def __init__(self, command, folder):
        self.sock = os.path.join(folder, "tmux.sock")
        self.tmux(["new-session", "-d", "-x", "120", "-y", "40", command])

    def tmux(self, args, **kw):
        return subprocess.run(["tmux", "-S", self.sock, *args], check=True, timeout=10,
                              capture_output=True, text=True, **kw)

    def keys(self, *keys):
        self.tmux(["send-keys", *keys])

    def type_line(self, text):
        self.keys("-l", text)
        self.keys("Enter")

    def screen(self):
        return self.tmux(["capture-pane", "-p", "-J"]).stdout

    def wait_screen(self, predicate, timeout=10):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            s = self.screen()
            if predicate(s):
                return s
            time.sleep(0.1)
        raise AssertionError("the screen never showed it:\n" + self.screen())

    def kill(self):
        subprocess.run(["tmux", "-S", self.sock, "kill-server"], timeout=10,
                       capture_output=True)


@unittest.skipUnless(shutil.which("tmux"), "tmux is not installed (scripts/install-deps.sh)")
class Terminal(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory(prefix="ilmr-repl-")
        self.out = os.path.join(self.dir.name, "exit")
        self.t = Tmux(f"{ILMR_RUN} --live; echo exit=$? > {self.out}; sleep 60", self.dir.name)

    def tearDown(self):
        self.t.kill()
        self.dir.cleanup()

    def exit_status(self, timeout=20):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if os.path.exists(self.out):
                with open(self.out) as f:
                    text = f.read().strip()
                if text:
                    return text
            time.sleep(0.1)
        raise AssertionError("ilmr-run did not exit:\n" + self.t.screen())

    def test_completion_rejection_stop_cont_and_quit_at_rest(self):
        t = self.t
        t.wait_screen(lambda s: "ilmr> " in s)
        # Tab completes a command name from the catalog.
        t.keys("-l", "goa")
        t.keys("Tab")
        t.wait_screen(lambda s: "ilmr> goahead" in s)
        t.keys("-l", "(5)")
        t.keys("Enter")
        t.wait_screen(lambda s: "accepted: goahead #0" in s)
        # A rejected line shows the checker's message with line:col and id.
        t.type_line("speed(5)")
        t.wait_screen(lambda s: "1:7: error: speed 5 m/s is beyond" in s
                      and "[CheckSpeedAboveMax]" in s)
        # Variables complete too, once a line made them.
        t.type_line("door_count = 1")
        t.keys("-l", "door_")
        t.keys("Tab")
        t.wait_screen(lambda s: "ilmr> door_count" in s)
        t.keys("C-u")
        # stop while the movement runs: it is suspended and the robot stands.
        time.sleep(1.0)
        t.type_line("stop")
        t.wait_screen(lambda s: "done" in s.split("ilmr> stop")[-1])
        time.sleep(1.5)
        t.type_line(":status")
        s = t.wait_screen(lambda s: "[stopped]" in s and "goahead #0 (suspended)" in s)
        self.assertIn("v=0.00 m/s", s.split("ilmr> :status")[-1])
        t.type_line("cont")
        time.sleep(1.0)
        t.type_line(":status")
        s = t.wait_screen(lambda s: "goahead #0 (running)" in s.split("ilmr> :status")[-1])
        # :quit: a controlled stop first, then the process ends at rest.
        t.type_line(":quit")
        t.wait_screen(lambda s: "at rest at (" in s)
        self.assertEqual(self.exit_status(), "exit=0")

    def test_held_lines_and_help(self):
        t = self.t
        t.wait_screen(lambda s: "ilmr> " in s)
        t.type_line("x = 0")
        t.type_line("while(x < 3)")
        t.wait_screen(lambda s: "held: expected `endwhile` to close `while`" in s)
        t.wait_screen(lambda s: "....> " in s)
        t.type_line("x = x + 1")
        t.type_line("endwhile")
        t.wait_screen(lambda s: s.count("accepted") >= 2)
        t.type_line(":help goahead")
        t.wait_screen(lambda s: "goahead(" in s and "(movement)" in s)
        t.keys("C-d")
        t.wait_screen(lambda s: "at rest at (" in s)
        self.assertEqual(self.exit_status(), "exit=0")


class Scripted(unittest.TestCase):
    def run_script(self, script, *args, timeout=60):
        return subprocess.run([ILMR_RUN, "--live", *args], input=script, capture_output=True,
                              text=True, timeout=timeout)

    def test_lines_from_stdin_get_answers_and_the_run_ends_at_rest(self):
        r = self.run_script("speed(0.5)\ng = goahead(1)\nspeed(5)\nwhile(1 < 2\n\n:status\n")
        lines = r.stdout.splitlines()
        self.assertEqual(lines[0], "accepted: speed #0")
        self.assertEqual(lines[1], "accepted: goahead #1")
        self.assertEqual(lines[2], "rejected: line rejected: check error")
        self.assertIn("[CheckSpeedAboveMax]", lines[3])
        self.assertTrue(lines[4].startswith("rejected: line rejected: syntax error"), lines)
        self.assertIn("goahead #1 ended: done", r.stdout)
        self.assertRegex(lines[-1], r"^at rest at \(1\.0\d, -?0\.0\d, ")
        self.assertEqual(r.returncode, 0, r.stderr)

    def test_task_file_then_input(self):
        with tempfile.NamedTemporaryFile("w", suffix=".ilmr", delete=False) as f:
            f.write("// robot: moro\nspeed(0.4)\ng = goahead(0.5)\n")
        try:
            r = self.run_script("wait(g)\nh = goahead(0.5)\n", "--task", f.name)
            self.assertIn("accepted: goahead", r.stdout)
            self.assertIn("ended: done", r.stdout)
            self.assertRegex(r.stdout.splitlines()[-1], r"^at rest at \(1\.0\d, ")
            bad = self.run_script("", "--task", "/nonexistent.ilmr")
            self.assertEqual(bad.returncode, 2)
        finally:
            os.unlink(f.name)


if __name__ == "__main__":
    unittest.main()
