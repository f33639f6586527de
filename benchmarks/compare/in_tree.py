"""in_tree.py TREE SCRIPT [ARGS...]: run SCRIPT with the govjax of the source tree TREE (the
editable install's finder set aside, as run_tree.py does for the command line)."""
import runpy
import sys

tree, script = sys.argv[1], sys.argv[2]
sys.argv = [script] + sys.argv[3:]
sys.meta_path[:] = [f for f in sys.meta_path if "editable" not in type(f).__module__
                    and "editable" not in getattr(f, "__module__", "")]
sys.path.insert(0, tree)
runpy.run_path(script, run_name="__main__")
