#!/usr/bin/python3
"""The one-way module rule, checked: every `#include "g2p/<module>/..."` in a module's sources,
headers and tests names the module itself or one it declares in its CMakeLists.txt (DEPS or
PRIVATE_DEPS of g2p_module), and every declared module comes earlier in G2P_MODULES (no upward
or circular dependency). torch is included only by the model module. Run by scripts/test.sh
(so `.ci/run` fails on a violation) and as the CTest test `modules_check`.

    scripts/check_modules.py [REPO]     exit 0: clean; 1: violations (each printed as file:line)
"""
import os
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^">]+)[">]')


def modules_in_order(root):
    text = open(os.path.join(root, "CMakeLists.txt")).read()
    m = re.search(r"set\(G2P_MODULES ([^)]*)\)", text)
    if not m:
        sys.exit("check_modules: no set(G2P_MODULES ...) in CMakeLists.txt")
    return m.group(1).split()


def declared(root, module):
    """g2p::<x> names in the module's g2p_module(...) call (DEPS and PRIVATE_DEPS)."""
    path = os.path.join(root, "src", module, "CMakeLists.txt")
    text = open(path).read()
    call = re.search(r"g2p_module\((.*?)\)\s*$", text, re.S | re.M)
    if not call:
        sys.exit(f"check_modules: {path} has no g2p_module(...)")
    return set(re.findall(r"g2p::(\w+)", call.group(1)))


def files_of(root, module):
    for base in (os.path.join("src", module), os.path.join("include", "g2p", module),
                 os.path.join("tests", module)):
        for d, _, names in os.walk(os.path.join(root, base)):
            for n in names:
                if n.endswith((".h", ".cc")):
                    yield os.path.relpath(os.path.join(d, n), root)


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else
                           os.path.join(os.path.dirname(__file__), ".."))
    order = modules_in_order(root)
    rank = {m: i for i, m in enumerate(order)}
    problems = []
    for module in order:
        if not os.path.isdir(os.path.join(root, "src", module)):
            continue
        deps = declared(root, module)
        for d in sorted(deps):
            if d in rank and rank[d] >= rank[module]:
                problems.append(f"src/{module}/CMakeLists.txt: declares g2p::{d}, which is not "
                                f"below {module} in G2P_MODULES ({' -> '.join(order)})")
        for path in files_of(root, module):
            is_test = path.startswith("tests" + os.sep)
            # the IPOPT reference is its own library on top of mpc: only it, the mpc tests and
            # the apps include it
            in_reference = f"{os.sep}reference{os.sep}" in path
            for lineno, line in enumerate(open(os.path.join(root, path)), 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                inc = m.group(1)
                where = f"{path}:{lineno}"
                if inc.startswith("torch/") or inc.startswith("ATen/") or inc.startswith("c10/"):
                    if module != "model":
                        problems.append(f"{where}: includes <{inc}>: only the model module sees torch")
                    continue
                if not inc.startswith("g2p/"):
                    continue
                parts = inc.split("/")
                if len(parts) < 3:
                    continue
                used = parts[1]
                if used not in rank:
                    continue
                if used == "mpc" and parts[2] == "reference" and module == "mpc" and \
                        not (in_reference or is_test):
                    problems.append(f"{where}: the mpc library includes {inc} (the IPOPT "
                                    "reference sits on top of mpc)")
                if used == module:
                    continue
                if rank[used] > rank[module]:
                    problems.append(f"{where}: includes {inc}: {used} is above {module} "
                                    f"(the rule: {' -> '.join(order)})")
                elif used not in deps and not is_test:
                    problems.append(f"{where}: includes {inc} but src/{module}/CMakeLists.txt "
                                    f"does not declare g2p::{used}")
    for p in problems:
        print(p)
    if problems:
        print(f"check_modules: {len(problems)} violation(s) of the module rule")
        return 1
    print(f"check_modules: {len(order)} modules, one-way rule holds")
    return 0


if __name__ == "__main__":
    sys.exit(main())
