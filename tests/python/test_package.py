"""The package as shipped: its files, the type stubs matching what the module holds, the docstrings."""

import ast
import inspect
import os

import pytest

import dhik

PACKAGE = os.path.dirname(dhik.__file__)


def stub():
    with open(os.path.join(PACKAGE, "__init__.pyi")) as f:
        return ast.parse(f.read())


def test_the_package_holds_the_extension_the_stubs_and_the_marker():
    names = os.listdir(PACKAGE)
    assert "__init__.py" in names and "__init__.pyi" in names and "py.typed" in names
    assert any(n.startswith("_dhik.") and n.endswith(".so") for n in names)
    assert dhik.__version__.count(".") == 2


def test_every_public_name_is_in_the_stubs_and_back():
    tree = stub()
    stubbed = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    stubbed |= {t.id for n in tree.body if isinstance(n, ast.AnnAssign) for t in [n.target]}
    public = set(dhik.__all__)
    assert public <= stubbed | {"__version__"}, public - stubbed
    for name in public:
        assert hasattr(dhik, name), name
    # And back: what the stub names without a leading _ is importable (typing-only names start with _).
    for name in stubbed:
        assert name.startswith("_") or hasattr(dhik, name), name


@pytest.mark.parametrize("cls", ["Robot", "IkResult", "BatchResult", "IkSolutions", "PathResult"])
def test_the_stubbed_members_exist(cls):
    node = next(n for n in stub().body if isinstance(n, ast.ClassDef) and n.name == cls)
    members = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
    members |= {n.target.id for n in node.body if isinstance(n, ast.AnnAssign)}
    runtime = {m for m in dir(getattr(dhik, cls)) if not m.startswith("_")}
    assert members - {"__len__", "__bool__"} == runtime, (members ^ runtime)


def test_ik_signature_matches_its_stub():
    robot = next(n for n in stub().body if isinstance(n, ast.ClassDef) and n.name == "Robot")
    for method in ("ik",):
        node = next(n for n in robot.body if isinstance(n, ast.FunctionDef) and n.name == method)
        stubbed = [a.arg for a in node.args.args[1:]] + [a.arg for a in node.args.kwonlyargs]
        actual = [p for p in inspect.signature(getattr(dhik.Robot, method)).parameters if p != "self"]
        assert stubbed + [node.args.kwarg.arg] == actual


@pytest.mark.parametrize("method", ["ik_all", "path", "line", "branch_of"])
def test_signature_matches_its_stub(method):
    robot = next(n for n in stub().body if isinstance(n, ast.ClassDef) and n.name == "Robot")
    node = next(n for n in robot.body if isinstance(n, ast.FunctionDef) and n.name == method)
    stubbed = [a.arg for a in node.args.args[1:]] + (["*"] if node.args.kwonlyargs else [])
    stubbed += [a.arg for a in node.args.kwonlyargs]
    stubbed_defaults = [ast.literal_eval(d) for d in node.args.defaults + node.args.kw_defaults]
    # pybind11 writes the signature as the docstring's first line
    first = getattr(dhik.Robot, method).__doc__.splitlines()[0]
    params = [p.strip() for p in first[first.index("(") + 1:first.rindex(") ->")].split(",")][1:]  # less self
    assert [p.split(":")[0] for p in params] == stubbed, params
    defaults = [p.split(" = ")[1] for p in params if " = " in p]
    assert [repr(d) for d in stubbed_defaults] == defaults


def test_help_says_what_the_options_are():
    doc = dhik.Robot.ik.__doc__
    for word in ("target", "q0", "tol", "budget_ms", "weights", "seed", "solver", "'jacobian'", "candidates",
                 "paper_tol", "attenuation", "record_trace", "invalid_input", "GIL"):
        assert word in doc, word
    for word in ("first_index", "batch_random_seed", "STATUS_NAMES", "(N, 7)"):
        assert word in dhik.Robot.ik_batch.__doc__, word
    for word in ("'auto'", "hold_joint", "hold_value", "kinematic_class"):
        assert word in doc, word
    for word in ("q0", "copies", "hold_joint", "hold_value", "max_attempts", "closed_form", "numerical", "complete",
                 "branch", "nearest()", "invalid_input", "ValueError", "GIL"):
        assert word in dhik.Robot.ik_all.__doc__, word
    for word in ("shoulder", "elbow", "wrist", "family", "nearest()"):
        assert word in dhik.IkSolutions.__doc__, word
    for word in ("poses", "(N, 7)", "start", "max_joint_step", "max_prismatic_step", "max_depth", "weights",
                 "'mid_limits'", "'manipulability'", "branch_labels", "keep_branch", "smooth", "failed_index", "'joint_limit'",
                 "'singularity'", "invalid_input", "ValueError", "GIL"):
        assert word in dhik.Robot.path.__doc__, word
    for word in ("complete", "discontinuous", "max_step_joint", "subdivisions", "point_status", "STATUS_NAMES",
                 "failed_index", "issue", "joint", "branch_changes", "shoulder"):
        assert word in dhik.PathResult.__doc__, word
    for word in ("steps + 1", "slerped", "quaternion", "ValueError"):
        assert word in dhik.Robot.line.__doc__, word
    for word in ("shoulder", "elbow", "wrist", "ik_all", "singular", "ValueError"):
        assert word in dhik.Robot.branch_of.__doc__, word
    assert "three_parallel" in dhik.Robot.kinematic_class.__doc__
    assert "continuous" in dhik.Robot.lower.__doc__
