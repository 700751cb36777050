"""The one way the Python checkers count, so that a checker that is given nothing fails.

    sys.path.insert(0, <this folder>)
    from checks import Checks
    c = Checks()
    c.check(r.returncode == 0, "bus-budget exits 0: " + r.stderr)
    ...
    c.finish()  # prints "N passed, M failed" on its own line; exits 1 if any failed or none ran

A failed check is printed at once ("FAIL: what") and kept in `failures` (for a JSON report).
A run that checked nothing (an empty trace, a list that came back empty, a loop that never ran)
fails instead of passing: that is what this adds over a list of failures.
"""
import sys


class Checks:
    def __init__(self):
        self.passed = 0
        self.failures = []

    def check(self, condition, what):
        """Counts one check; returns the condition so that a caller can skip what depends on it."""
        if condition:
            self.passed += 1
        else:
            self.failures.append(what)
            print(f"FAIL: {what}", flush=True)
        return bool(condition)

    def ok(self):
        return not self.failures and self.passed > 0

    def status(self):
        """The exit code: 0 only if something was checked and nothing failed."""
        return 0 if self.ok() else 1

    def finish(self):
        """Prints the count on its own line (the socketcan tier's shell script looks for it) and exits."""
        if self.passed + len(self.failures) == 0:
            print("FAIL: nothing was checked", flush=True)
        print(f"{self.passed} passed, {len(self.failures)} failed", flush=True)
        sys.exit(self.status())
