"""docs/LIVE.md's planner example, run as written against `ilmr-run --listen`."""
import os
import re
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(__file__))
from planner_client import Server  # noqa: E402

DOC = os.path.join(os.path.dirname(__file__), "..", "..", "docs", "LIVE.md")


class DocsExample(unittest.TestCase):
    def test_the_planner_example_drives_a_square(self):
        with open(DOC, encoding="utf-8") as f:
            text = f.read()
        m = re.search(r"<!-- planner-example -->\n```python\n(.*?)```", text, re.S)
        self.assertIsNotNone(m, "docs/LIVE.md has no planner example block")
        with tempfile.NamedTemporaryFile("w", suffix=".py", delete=False) as f:
            f.write(m.group(1))
        try:
            with Server() as srv:
                r = subprocess.run([sys.executable, f.name, srv.address], capture_output=True,
                                   text=True, timeout=120)
                self.assertEqual(r.returncode, 0, r.stderr)
                m = re.search(r"back at \((-?[\d.]+), (-?[\d.]+)\)", r.stdout)
                self.assertIsNotNone(m, r.stdout)
                self.assertLess(abs(float(m.group(1))), 0.3, r.stdout)
                self.assertLess(abs(float(m.group(2))), 0.3, r.stdout)
        finally:
            os.unlink(f.name)


if __name__ == "__main__":
    unittest.main()
