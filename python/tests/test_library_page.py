"""docs/library.md's Python example prints what the page says it prints (run from a directory
holding the bundled recordings, so that its outputs land there, not in the source tree)."""

import os
import re
import subprocess
import sys
import tempfile
import unittest

import cli


class LibraryPage(unittest.TestCase):
    def test_example_prints_its_output(self):
        with open(os.path.join(cli.SOURCE_DIR, "docs", "library.md"), encoding="utf-8") as readme:
            text = readme.read()
        example = re.search(r"<!-- example: begin -->\n```python\n(.*?)```\nprints\n```\n(.*?)```\n"
                            r"<!-- example: end -->", text, re.DOTALL)
        self.assertIsNotNone(example, "no example between the markers")
        code, output = example.groups()
        with tempfile.TemporaryDirectory() as directory:
            os.symlink(os.path.join(cli.SOURCE_DIR, "datasets"),
                       os.path.join(directory, "datasets"))
            done = subprocess.run([sys.executable, "-c", code], cwd=directory,
                                  capture_output=True, text=True, check=False)
            self.assertEqual(done.returncode, 0, done.stderr)
            self.assertEqual(done.stdout, output)
            self.assertTrue(os.path.exists(os.path.join(directory, "cal.json")))


if __name__ == "__main__":
    unittest.main()
