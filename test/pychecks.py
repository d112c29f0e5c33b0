"""The one check helper of the Python tests, on unittest: `check(name, cond, detail)` is a subTest of the
running TestCase (every check runs, each failure is reported with its name), and `run_checks(body)` runs
`body()` as one unittest test and returns the exit status (0: every check passed)."""
import sys
import unittest

_case = []


def check(name, cond, detail=""):
    case = _case[-1]
    with case.subTest(check=name):
        case.assertTrue(cond, "%s%s" % (name, "  [%s]" % detail if detail else ""))
    print(("PASS " if cond else "FAIL ") + name, flush=True)


def run_checks(body, name=None):
    class Checks(unittest.TestCase):
        def test_checks(self):
            _case.append(self)
            try:
                rc = body()
                self.assertIn(rc, (0, None), "the test body returned %r" % (rc,))
            finally:
                _case.pop()

    Checks.__name__ = name or body.__module__
    suite = unittest.defaultTestLoader.loadTestsFromTestCase(Checks)
    result = unittest.TextTestRunner(stream=sys.stdout, verbosity=1).run(suite)
    return 0 if result.wasSuccessful() else 1
