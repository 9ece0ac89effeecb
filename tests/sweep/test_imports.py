"""The packages sweep/ and plots/ import without circles: no module imports one that imports it back, directly or
around a loop (an import inside a function counts as much as one at the top); no module or test of theirs touches
sys.path, and none imports a sibling by its bare name (which works only with the folder itself on sys.path); every
module imports. A failure names the loop, or the file and line."""
import ast
import importlib
import os
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PACKAGES = ("sweep", "plots")  # the import graph's nodes: their modules
TESTS = ("tests/sweep", "tests/plots")  # checked for sys.path edits too


def package_modules():
    """{module name: path} of every module of PACKAGES, the packages themselves included."""
    found = {}
    for package in PACKAGES:
        folder = os.path.join(ROOT, package)
        for name in sorted(os.listdir(folder)):
            if name.endswith(".py"):
                module = package if name == "__init__.py" else f"{package}.{name[:-3]}"
                found[module] = os.path.join(folder, name)
    return found


def parse(path):
    with open(path) as f:
        return ast.parse(f.read(), filename=path)


def imported(module, tree, known):
    """[(module imported, line)] of every import in tree (at any depth) of a module in known, and
    [(bare name, line)] of the imports that name a sibling of module's package without the package."""
    package = module.split(".")[0]
    # (sweep/sweep.py's bare name is the package's: `import sweep` is the package)
    siblings = {m.split(".", 1)[1] for m in known if m.startswith(package + ".")} - set(PACKAGES)
    edges, bare = [], []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name in known:
                    edges.append((alias.name, node.lineno))
                elif alias.name in siblings:
                    bare.append((alias.name, node.lineno))
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: from . import x, from .x import y
                base = ".".join(module.split(".")[:-node.level] or [package])
                source = f"{base}.{node.module}" if node.module else base
            else:
                source = node.module or ""
            if node.level == 0 and source in siblings:
                bare.append((source, node.lineno))
                continue
            if source in known and source != package:
                edges.append((source, node.lineno))
            for alias in node.names:  # from sweep import runs: the module sweep.runs
                if f"{source}.{alias.name}" in known:
                    edges.append((f"{source}.{alias.name}", node.lineno))
    return edges, bare


def find_cycle(graph):
    """A loop of graph ({node: [nodes it imports]}) as [a, b, ..., a], or None when there is none."""
    state, stack = {}, []  # state: 1 while on the stack, 2 when done

    def visit(node):
        state[node] = 1
        stack.append(node)
        for target in graph.get(node, ()):
            if state.get(target) == 1:
                return stack[stack.index(target):] + [target]
            if target not in state:
                loop = visit(target)
                if loop:
                    return loop
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            loop = visit(node)
            if loop:
                return loop
    return None


def sys_path_uses(tree):
    """Lines of tree that touch sys.path."""
    return sorted({node.lineno for node in ast.walk(tree) if isinstance(node, ast.Attribute) and node.attr == "path"
                   and isinstance(node.value, ast.Name) and node.value.id == "sys"})


class ImportGraphTest(unittest.TestCase):
    def setUp(self):
        self.modules = package_modules()
        self.trees = {m: parse(p) for m, p in self.modules.items()}

    def test_no_module_imports_one_that_imports_it_back(self):
        graph = {}
        for module, tree in self.trees.items():
            edges, _ = imported(module, tree, self.modules)
            graph[module] = sorted({target for target, _ in edges if target != module})
        loop = find_cycle(graph)
        self.assertIsNone(loop, f"modules import each other around a loop: {' -> '.join(loop or [])}")
        plots_on_sweep = [(m, t) for m, targets in graph.items() for t in targets
                          if m.startswith("plots") and t.startswith("sweep")]
        self.assertEqual(plots_on_sweep, [], "plots/ draws for sweep/, never the other way round")

    def test_siblings_are_imported_through_their_package(self):
        for module, tree in self.trees.items():
            _, bare = imported(module, tree, self.modules)
            for name, line in bare:
                self.fail(f"{self.modules[module]}:{line}: imports {name} by its bare name; "
                          f"write from {module.split('.')[0]} import {name}")

    def test_nothing_touches_sys_path(self):
        files = list(self.modules.values())
        for folder in TESTS:
            files += [os.path.join(ROOT, folder, n) for n in sorted(os.listdir(os.path.join(ROOT, folder)))
                      if n.endswith(".py")]
        for path in files:
            for line in sys_path_uses(parse(path)):
                self.fail(f"{path}:{line}: touches sys.path; the packages are found through PYTHONPATH "
                          "(or python3 -m from the repository root)")

    def test_every_module_imports(self):
        for module in self.modules:
            with self.subTest(module=module):
                importlib.import_module(module)

    def test_the_check_sees_loops_direct_or_around(self):
        self.assertEqual(find_cycle({"a": ["b"], "b": ["a"]}), ["a", "b", "a"])
        self.assertEqual(find_cycle({"a": ["b"], "b": ["c"], "c": ["a"], "d": []}), ["a", "b", "c", "a"])
        self.assertIsNone(find_cycle({"a": ["b", "c"], "b": ["c"], "c": []}))
        tree = ast.parse("import os\nfrom sweep import runs\ndef f():\n    from sweep.runs import gather\n"
                         "    import summary\n")
        known = {"sweep": "", "sweep.runs": "", "sweep.summary": "", "sweep.collect": ""}
        edges, bare = imported("sweep.collect", tree, known)
        self.assertEqual(edges, [("sweep.runs", 2), ("sweep.runs", 4)])
        self.assertEqual(bare, [("summary", 5)])
        self.assertEqual(sys_path_uses(ast.parse("import sys\nsys.path.insert(0, 'x')\n")), [2])


if __name__ == "__main__":
    unittest.main()
