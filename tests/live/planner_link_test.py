"""The planner link (ilmr-run --listen) driven by a real client over Unix and TCP sockets.

Each test starts its own `ilmr-run --listen` (simulated robot, paced to the wall
clock), bounded in time; ctest runs one class per entry (tests/live/CMakeLists.txt).
ILMR_SOAK_SECONDS sets the length of the 1,000 lines/s soak (default 3; the
`soak` ctest label runs it for 30).
"""
import json
import os
import signal
import socket
import stat
import subprocess
import sys
import time
import unittest

sys.path.insert(0, os.path.dirname(__file__))
from planner_client import PlannerClient, RpcError, Server  # noqa: E402


def speed_of(client):
    return client.call("status")["pose"]["v"]


def wait_at_rest(test, client, timeout=10):
    """Polls until the robot stands (|v| <= 1 mm/s), then asserts it does."""
    deadline = time.monotonic() + timeout
    while abs(speed_of(client)) > 1e-3 and time.monotonic() < deadline:
        time.sleep(0.05)
    test.assertLess(abs(speed_of(client)), 1e-3)


class Driving(unittest.TestCase):
    def test_feed_line_by_line_while_driving_and_change_speed(self):
        with Server() as srv:
            c = srv.client()
            r = c.call("feed", line="speed(0.3)")
            self.assertEqual(r["status"], "accepted")
            self.assertEqual([x["name"] for x in r["commands"]], ["speed"])
            r = c.call("feed", line="g = goahead(4)")
            self.assertEqual(r["status"], "accepted")
            self.assertEqual(r["commands"][0]["name"], "goahead")
            self.assertEqual(r["commands"][0]["var"], "g")
            deadline = time.monotonic() + 10
            while speed_of(c) < 0.25 and time.monotonic() < deadline:
                time.sleep(0.05)
            st = c.call("status")
            self.assertEqual(st["movement"]["name"], "goahead")
            self.assertAlmostEqual(st["pose"]["v"], 0.3, delta=0.05)
            # speed(v) applies at once, also to the running movement.
            self.assertEqual(c.call("feed", line="speed(0.6)")["status"], "accepted")
            deadline = time.monotonic() + 10
            while speed_of(c) < 0.55 and time.monotonic() < deadline:
                time.sleep(0.05)
            self.assertGreater(speed_of(c), 0.55)
            self.assertEqual(c.call("status")["movement"]["name"], "goahead")

    def test_a_fed_movement_reaches_the_hal_in_the_tick_after_it_starts(self):
        """feed → command_started → the HAL's first drive output (issue 17).

        docs/LANGUAGE.md "Timing": the line is taken at the next tick, the
        movement starts there and its first controller step (the first drive
        output, `cmd_v` of the pose notifications) comes one tick later.
        """
        with Server() as srv:
            c = srv.client()
            c.call("subscribe", pose_every=0.01)
            r = c.call("feed", line="g = goahead(1)")
            gid = r["commands"][0]["id"]
            started = c.wait_for(lambda m, p: m == "event" and p.get("event") == "command_started"
                                 and p.get("command") == gid)
            first = c.wait_for(lambda m, p: m == "pose" and (p.get("cmd_v") or 0) > 0)
            self.assertGreaterEqual(first["tick"], started["tick"])
            self.assertLessEqual(first["tick"] - started["tick"], 2, (started, first))

    def test_break_a_command_by_name(self):
        with Server() as srv:
            c = srv.client()
            c.call("subscribe", pose_every=0)
            r = c.call("feed", line="g = goahead(20)")
            gid = r["commands"][0]["id"]
            c.wait_for(lambda m, p: p.get("event") == "command_started" and p.get("command") == gid)
            self.assertEqual(c.call("break", name="goahead")["done"], True)
            ended = c.wait_for(lambda m, p: p.get("event") == "command_ended"
                               and p.get("command") == gid)
            self.assertEqual(ended["outcome"], "broken")
            g = [v for v in c.call("variables")["variables"] if v["name"] == "g"][0]
            self.assertEqual(g["status"], 1)

    def test_stop_and_cont_act_at_once(self):
        with Server() as srv:
            c = srv.client()
            c.call("feed", line="speed(0.5)")
            c.call("feed", line="goahead(10)")
            deadline = time.monotonic() + 10
            while speed_of(c) < 0.45 and time.monotonic() < deadline:
                time.sleep(0.05)
            c.call("stop")
            st = c.call("status")
            self.assertTrue(st["stopped"])
            self.assertEqual(st["movement"]["state"], "suspended")
            wait_at_rest(self, c)
            c.call("cont")
            deadline = time.monotonic() + 10
            while speed_of(c) < 0.3 and time.monotonic() < deadline:
                time.sleep(0.05)
            self.assertGreater(speed_of(c), 0.3)

    def test_load_a_whole_task_and_held_lines(self):
        with Server() as srv:
            c = srv.client()
            r = c.call("load", text="speed(0.4)\ng = goahead(1)\n\nx = 1\n")
            self.assertEqual(r["status"], "accepted")
            self.assertEqual([x["name"] for x in r["commands"]], ["speed", "goahead"])
            self.assertEqual(c.call("feed", line="while(x < 3)")["status"], "held")
            self.assertEqual(c.call("feed", line="x = x + 1")["status"], "held")
            self.assertEqual(c.call("feed", line="endwhile")["status"], "accepted")
            bad = c.call("load", text="if(x > 1)\nspeed(0.2)\n")
            self.assertEqual(bad["status"], "rejected")  # an open if in a task is an error
            deadline = time.monotonic() + 5
            while time.monotonic() < deadline:
                xs = [v for v in c.call("variables")["variables"] if v["name"] == "x"]
                if xs and xs[0]["value"] == 3:
                    break
                time.sleep(0.05)
            self.assertEqual(xs[0]["value"], 3)

    def test_rejected_line_has_the_checkers_diagnostics(self):
        with Server() as srv:
            c = srv.client()
            r = c.call("feed", line="speed(5)")
            self.assertEqual(r["status"], "rejected")
            d = r["diagnostics"][0]
            self.assertEqual(d["id"], "CheckSpeedAboveMax")
            self.assertEqual((d["line"], d["col"]), (1, 7))
            self.assertTrue(d["text"].startswith("1:7: error:"), d["text"])
            self.assertTrue(d["text"].endswith("[CheckSpeedAboveMax]"))
            with self.assertRaises(RpcError) as e:
                c.call("feed", line="speed(0.2)\nspeed(0.3)")
            self.assertEqual(e.exception.code, -32602)


class Events(unittest.TestCase):
    def test_subscribe_gets_events_in_order_and_from_a_tick(self):
        with Server() as srv:
            c = srv.client()
            r = c.call("feed", line="g = goahead(0.5)")
            gid = r["commands"][0]["id"]
            c.call("subscribe", from_tick=0, pose_every=0.2)
            c.wait_for(lambda m, p: p.get("event") == "command_ended" and p.get("command") == gid)
            ev = c.events()
            kinds = [e["event"] for e in ev if e.get("command") == gid]
            self.assertEqual(kinds[0], "command_queued" if "command_queued" in kinds else
                             "command_got_lock")
            for first, then in [("command_got_lock", "command_started"),
                                ("command_started", "command_ended")]:
                self.assertLess(kinds.index(first), kinds.index(then), kinds)
            accepted = [e for e in ev if e["event"] == "input_accepted"]
            self.assertEqual(len(accepted), 1)  # replayed from tick 0
            self.assertLess(ev.index(accepted[0]), ev.index(
                [e for e in ev if e.get("command") == gid][0]))
            ticks = [e["tick"] for e in ev]
            self.assertEqual(ticks, sorted(ticks))
            poses = [p for m, p in c.notifications if m == "pose"]
            self.assertGreater(len(poses), 0)
            self.assertGreater(poses[-1]["x"], poses[0]["x"])


class Control(unittest.TestCase):
    def test_one_controlling_client_others_read_only(self):
        with Server() as srv:
            a = srv.client()
            b = srv.client()
            a.call("feed", line="speed(0.4)")
            with self.assertRaises(RpcError) as e:
                b.call("feed", line="speed(0.2)")
            self.assertEqual(e.exception.code, -32001)
            with self.assertRaises(RpcError):
                b.call("stop")
            self.assertEqual(b.call("status")["control"], "other")
            self.assertEqual(a.call("status")["control"], "you")
            a.call("feed", line="goahead(10)")
            deadline = time.monotonic() + 10
            while speed_of(b) < 0.3 and time.monotonic() < deadline:
                time.sleep(0.05)
            # The controller goes away: a controlled stop; control is free.
            a.close()
            deadline = time.monotonic() + 5
            while not b.call("status")["stopped"] and time.monotonic() < deadline:
                time.sleep(0.05)
            st = b.call("status")
            self.assertTrue(st["stopped"])
            self.assertEqual(st["control"], "free")
            wait_at_rest(self, b)
            b.call("cont")  # b takes control
            self.assertEqual(b.call("status")["control"], "you")

    def test_keep_on_disconnect(self):
        with Server("--keep-on-disconnect") as srv:
            a = srv.client()
            a.call("feed", line="goahead(10)")
            a.close()
            b = srv.client()
            time.sleep(0.5)
            self.assertFalse(b.call("status")["stopped"])

    def test_a_silent_controller_misses_its_heartbeat_and_the_robot_stops(self):
        """BAD-INPUTS P-10: --heartbeat 0.5; the controlling client goes quiet while moving."""
        with Server("--heartbeat", "0.5") as srv:
            a = srv.client()
            b = srv.client()
            a.call("feed", line="speed(0.5)")
            a.call("feed", line="goahead(20)")
            deadline = time.monotonic() + 10
            while speed_of(b) < 0.4 and time.monotonic() < deadline:
                a.call("status")  # the heartbeat: any message
                time.sleep(0.1)
            self.assertGreaterEqual(speed_of(b), 0.4)
            self.assertEqual(b.call("status")["control"], "other")
            # a sends nothing from here: within 0.5 s and a tick it loses control.
            lost = a.wait_for(lambda m, p: m == "control", timeout=5)
            self.assertEqual(lost["control"], "released")
            self.assertIn("--heartbeat", lost["why"])
            st = b.call("status")
            self.assertTrue(st["stopped"])
            self.assertEqual(st["control"], "free")
            wait_at_rest(self, b)
            time.sleep(0.5)  # no automatic restart
            self.assertLess(abs(speed_of(b)), 1e-3)

    def test_a_retried_request_is_answered_again_not_run_twice(self):
        """BAD-INPUTS P-07: a retry after a timeout (the same id) gets the first reply."""
        with Server() as srv:
            c = srv.client()

            def send(msg_id, method, **params):
                c.send_raw((json.dumps({"jsonrpc": "2.0", "id": msg_id, "method": method,
                                        "params": params}) + "\n").encode())
                return c.reply(msg_id)

            first = send("feed-1", "feed", line="n = 1")
            self.assertEqual(first["result"]["status"], "accepted")
            self.assertEqual(send("feed-2", "feed", line="n = n + 1")["result"]["status"],
                             "accepted")
            again = send("feed-2", "feed", line="n = n + 1")  # the retry
            self.assertEqual(again, send("feed-2", "feed", line="n = n + 1"))
            deadline = time.monotonic() + 5
            n = None
            while time.monotonic() < deadline:
                ns = [v for v in c.call("variables")["variables"] if v["name"] == "n"]
                n = ns[0]["value"] if ns else None
                if n == 2:
                    break
                time.sleep(0.05)
            time.sleep(0.2)  # several ticks: a second run would have made it 3
            ns = [v for v in c.call("variables")["variables"] if v["name"] == "n"]
            self.assertEqual(ns[0]["value"], 2)
            # The same id for a different request is an error, and is not run.
            other = send("feed-2", "feed", line="n = 10")
            self.assertEqual(other["error"]["code"], -32600)
            self.assertIn("already used", other["error"]["message"])
            ns = [v for v in c.call("variables")["variables"] if v["name"] == "n"]
            self.assertEqual(ns[0]["value"], 2)

    def test_a_reconnecting_client_resumes_its_session_and_a_stale_one_is_refused(self):
        """BAD-INPUTS P-13 (and P-07 across a reconnection)."""
        with Server("--keep-on-disconnect") as srv:
            a = srv.client()
            session = a.call("status")["session"]
            a.call("feed", line="k = 0")
            msg = {"jsonrpc": "2.0", "id": "inc-1", "method": "feed",
                   "params": {"line": "k = k + 1"}}
            a.send_raw((json.dumps(msg) + "\n").encode())
            first = a.reply("inc-1")
            self.assertEqual(first["result"]["status"], "accepted")
            a.close()  # the reply was lost, say: the client reconnects and retries
            b = srv.client()
            self.assertNotEqual(b.call("status")["session"], session)
            with self.assertRaises(RpcError) as e:
                b.call("resume", session="0" * 32)
            self.assertEqual(e.exception.code, -32005)
            self.assertIn("status", str(e.exception))
            r = b.call("resume", session=session)
            self.assertEqual(r["session"], session)
            b.send_raw((json.dumps(msg) + "\n").encode())
            self.assertEqual(b.reply("inc-1"), first)  # answered again, not run again
            time.sleep(0.3)  # many ticks
            ks = [v for v in b.call("variables")["variables"] if v["name"] == "k"]
            self.assertEqual(ks[0]["value"], 1)

    def test_an_estop_halts_every_task_and_only_an_explicit_reset_lifts_it(self):
        """BAD-INPUTS H-13: pressed at 3 s of robot time, released at 5 s.

        Every task halts in the tick it is seen; the latch outlives the
        release; `reset` is refused while it is pressed; after the reset
        nothing resumes, and what is fed next runs.
        """
        with Server("--fault", "estop@3:until=5") as srv:
            c = srv.client()
            self.assertIsNone(c.call("status")["protective_stop"])
            with self.assertRaises(RpcError) as e:
                c.call("reset")
            self.assertIn("no protective stop", e.exception.message)
            c.call("feed", line="speed(0.5)")
            c.call("feed", line="g = goahead(30)")
            c.call("feed", line="")
            c.call("feed", line="b = sensor(battery,forever)")
            deadline = time.monotonic() + 15
            st = c.call("status")
            while st["protective_stop"] is None and time.monotonic() < deadline:
                time.sleep(0.02)
                st = c.call("status")
            self.assertIn("the emergency stop is pressed (t=3.00 s)", st["protective_stop"])
            self.assertTrue(st["estop_pressed"])
            self.assertLess(st["pose"]["t"], 5)
            self.assertEqual(st["commands"], [], "every task is halted")
            with self.assertRaises(RpcError) as e:
                c.call("reset")
            self.assertIn("the emergency stop is still pressed", e.exception.message)
            # Nothing new may start while it is latched (it would run after a reset).
            r = c.call("feed", line="goahead(1)")
            self.assertEqual(r["status"], "rejected")
            self.assertIn("protective stop is latched", r["message"])
            wait_at_rest(self, c)
            # Released: nothing restarts by itself, the latch holds.
            while st["pose"]["t"] < 5.5 and time.monotonic() < deadline:
                time.sleep(0.05)
                st = c.call("status")
            self.assertFalse(st["estop_pressed"])
            self.assertIsNotNone(st["protective_stop"])
            self.assertEqual(st["commands"], [])
            self.assertLess(abs(st["pose"]["v"]), 1e-3)
            self.assertEqual(c.call("reset")["done"], True)
            st = c.call("status")
            self.assertIsNone(st["protective_stop"])
            self.assertEqual(st["commands"], [], "nothing resumes after the reset")
            x0 = st["pose"]["x"]
            c.call("feed", line="goahead(1)")
            while c.call("status")["pose"]["x"] < x0 + 0.2 and time.monotonic() < deadline + 10:
                time.sleep(0.05)
            self.assertGreater(c.call("status")["pose"]["x"], x0 + 0.2)

    def test_priority_block_refuses_outside_input_and_says_so(self):
        with Server() as srv:
            c = srv.client()
            for line in ["x = 1", "if(x == 1)", "priority = highest", "g = goahead(1)"]:
                c.call("feed", line=line)
            self.assertEqual(c.call("feed", line="endif")["status"], "accepted")
            deadline = time.monotonic() + 5
            while c.call("status")["accepts_input"] and time.monotonic() < deadline:
                time.sleep(0.02)
            r = c.call("feed", line="speed(0.2)")
            self.assertEqual(r["status"], "rejected")
            self.assertEqual(r["diagnostics"][0]["id"], "RunInputRefused")
            self.assertIn("priority", r["message"])
            with self.assertRaises(RpcError) as e:
                c.call("stop")
            self.assertEqual(e.exception.code, -32003)
            self.assertIn("priority", e.exception.message)
            deadline = time.monotonic() + 15
            while not c.call("status")["accepts_input"] and time.monotonic() < deadline:
                time.sleep(0.1)
            self.assertEqual(c.call("feed", line="speed(0.2)")["status"], "accepted")


class Faults(unittest.TestCase):
    def test_100_malformed_messages_each_get_an_error_and_the_robot_goes_on(self):
        with Server() as srv:
            c = srv.client()
            t0 = c.call("status")["tick"]
            bad = [b"{", b"[]", b"[1,2]", b"42", b'"x"', b"null", b'{"jsonrpc":"1.0","id":1,'
                   b'"method":"status"}', b'{"jsonrpc":"2.0","id":1}', b'{"jsonrpc":"2.0",'
                   b'"id":1,"method":7}', b'{"jsonrpc":"2.0","id":1,"method":"nope"}',
                   b'{"jsonrpc":"2.0","id":1,"method":"feed","params":[1]}',
                   b'{"jsonrpc":"2.0","id":1,"method":"feed","params":{"line":3}}',
                   b'{"jsonrpc":"2.0","id":{"a":1},"method":"status"}', b"\xff\xfe\x00garbage",
                   b'{"jsonrpc":"2.0","id":1,"method":"subscribe","params":{"from_tick":-4}}',
                   b'{"jsonrpc":"2.0","id":1,"method":"break","params":{"name":[]}}',
                   # a wrong type read unchecked ended the host (type_error)
                   b'{"jsonrpc":"2.0","id":1,"method":"subscribe","params":{"events":"yes"}}']
            sent = 0
            while sent < 100:
                c.send_raw(bad[sent % len(bad)] + b"\n")
                msg = c.reply(None, timeout=5)
                self.assertIn("error", msg, msg)
                self.assertIn(msg["error"]["code"],
                              [-32700, -32600, -32601, -32602], msg)
                sent += 1
            time.sleep(0.2)
            st = c.call("status")
            self.assertGreater(st["tick"], t0)  # the robot kept ticking

    def test_oversized_message_gets_an_error_and_the_connection_stays(self):
        with Server() as srv:
            c = srv.client()
            c.send_raw(b'{"jsonrpc":"2.0","id":1,"method":"feed","params":{"line":"'
                       + b"x" * (1 << 21) + b'"}}\n')
            msg = c.reply(None, timeout=10)
            self.assertEqual(msg["error"]["code"], -32000)
            self.assertIn("tick", c.call("status"))

    def test_half_written_message_times_out_with_an_error(self):
        with Server() as srv:
            c = srv.client()
            c.send_raw(b'{"jsonrpc":"2.0","id":5,"meth')
            t0 = time.monotonic()
            msg = c.reply(None, timeout=6)
            self.assertEqual(msg["error"]["code"], -32004)
            self.assertGreater(time.monotonic() - t0, 1.5)
            self.assertIn("tick", c.call("status"))

    def test_client_killed_mid_message(self):
        with Server() as srv:
            code = ("import socket,sys,time,json;s=socket.socket(socket.AF_UNIX);"
                    f"s.connect({srv.address[5:]!r});"
                    "s.sendall((json.dumps({'jsonrpc':'2.0','id':1,'method':'feed',"
                    "'params':{'line':'goahead(10)'}})+'\\n').encode());"
                    "s.recv(65536);s.sendall(b'{\"jsonrpc\":\"2.0\",\"id\":2,\"me');"
                    "print('ready',flush=True);time.sleep(60)")
            p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE)
            self.assertEqual(p.stdout.readline().strip(), b"ready")
            time.sleep(0.5)
            p.kill()
            p.wait()
            w = srv.client()
            deadline = time.monotonic() + 5
            while not w.call("status")["stopped"] and time.monotonic() < deadline:
                time.sleep(0.05)
            st = w.call("status")
            self.assertTrue(st["stopped"])  # it held control: a controlled stop
            t = st["tick"]
            time.sleep(0.3)
            self.assertGreater(w.call("status")["tick"], t)

    def test_a_client_that_stops_reading_is_dropped(self):
        with Server() as srv:
            slow = PlannerClient(srv.address)
            slow.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
            slow.call("subscribe", pose_every=0.01)
            slow.call("feed", line="x = 0")  # slow now holds control
            slow.call("load", text="while(x >= 0)\nx = x + 1\nendwhile\n")
            w = srv.client()
            deadline = time.monotonic() + 30
            dropped = False
            while time.monotonic() < deadline and not dropped:
                time.sleep(0.2)
                dropped = w.call("status")["control"] == "free"  # others are served meanwhile
            self.assertTrue(dropped, "the slow client was not dropped")
            self.assertTrue(any("stopped reading" in l for l in srv.stderr), srv.stderr)
            with self.assertRaises((ConnectionError, OSError, TimeoutError, ValueError)):
                while True:
                    slow.read_message(timeout=10)


class Tcp(unittest.TestCase):
    def test_token_is_required_and_owner_only(self):
        with Server(tcp=True) as srv:
            self.assertTrue(srv.address.startswith("tcp:127.0.0.1:"))
            mode = stat.S_IMODE(os.stat(srv.token_file).st_mode)
            self.assertEqual(mode, 0o600)
            c = srv.client(auth=False)
            with self.assertRaises(RpcError) as e:
                c.call("status")
            self.assertEqual(e.exception.code, -32002)
            with self.assertRaises(RpcError):
                c.call("auth", token="0" * 64)
            with self.assertRaises((ConnectionError, OSError)):
                c.call("status")
            good = srv.client()
            self.assertIn("tick", good.call("status"))
            self.assertEqual(good.call("feed", line="speed(0.3)")["status"], "accepted")


class Soak(unittest.TestCase):
    def test_1000_lines_per_second_none_lost_or_reordered(self):
        seconds = float(os.environ.get("ILMR_SOAK_SECONDS", "3"))
        n = int(1000 * seconds)
        with Server() as srv:
            c = srv.client()
            c.call("subscribe", pose_every=0)
            t0 = time.monotonic()
            sent = 0
            acks = 0
            pending = {}
            while acks < n:
                # Pace to 1,000 lines per second, pipelined.
                due = min(n, int((time.monotonic() - t0) * 1000) + 1)
                while sent < due:
                    sent += 1
                    msg = {"jsonrpc": "2.0", "id": sent, "method": "feed",
                           "params": {"line": f"x = {sent}"}}
                    c.send_raw((json.dumps(msg) + "\n").encode())
                    pending[sent] = True
                while acks < sent:
                    try:
                        msg = c.reply(None, timeout=0.001 if sent < n else 30)
                    except TimeoutError:
                        break
                    acks += 1
                    self.assertEqual(msg["id"], acks, "an ack out of order")
                    self.assertEqual(msg["result"]["status"], "accepted")
            elapsed = time.monotonic() - t0
            # The rate is the client's pacing; on a loaded 2-core machine the
            # acks may trail it, but every line must be answered, in order.
            print(f"{n} lines in {elapsed:.2f} s: {n / elapsed:.0f} lines/s", file=sys.stderr)
            self.assertLess(elapsed, seconds * 3 + 10, "could not keep up with 1,000 lines/s")
            c.wait_for(lambda m, p: p.get("event") == "variable_written" and p.get("value") == n,
                       timeout=30)
            accepted = [e["detail"] for e in c.events() if e["event"] == "input_accepted"]
            self.assertEqual(len(accepted), n)
            self.assertEqual(accepted, [f"#{i}: x = {i}" for i in range(1, n + 1)])
            writes = [e["value"] for e in c.events() if e["event"] == "variable_written"]
            self.assertEqual(writes, list(range(1, n + 1)))


if __name__ == "__main__":
    unittest.main()
