"""run_tree.py TREE ARGS...: the command line of the govjax source tree TREE, whatever govjax
the environment has installed (an editable install's finder would otherwise win over
PYTHONPATH, and both runs of a comparison would be the same tree).

    G="python benchmarks/compare/run_tree.py /path/to/old/checkout" bash benchmarks/compare/capture.sh OUT
"""
import sys

tree = sys.argv.pop(1)
sys.meta_path[:] = [f for f in sys.meta_path if "editable" not in type(f).__module__
                    and "editable" not in getattr(f, "__module__", "")]
sys.path.insert(0, tree)
import govjax  # noqa: E402

assert govjax.__file__.startswith(tree), (govjax.__file__, tree)
from govjax.cli import main  # noqa: E402

sys.exit(main())
