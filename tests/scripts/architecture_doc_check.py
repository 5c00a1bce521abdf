"""docs/architecture.md names only what exists: every file it names in backticks is in the tree,
every `name` (`file`) pair has the name in that file, and every other identifier it names is in
the code (src/, python/, scripts/, tests/, CMake files).

Run by CTest: architecture_doc_check.py SOURCE_DIR. Exit status 1 with each name that is not.
"""
import os
import re
import subprocess
import sys

source = sys.argv[1]
doc = open(os.path.join(source, "docs", "architecture.md"), encoding="utf-8").read()
files = subprocess.run(["git", "-C", source, "ls-files"], capture_output=True, text=True,
                       check=True).stdout.split()
if not files:  # not a git checkout (an unpacked archive): every file below the source
    files = [os.path.relpath(os.path.join(d, f), source)
             for d, _, names in os.walk(source) for f in names]
code = [f for f in files if f.split("/")[0] in ("src", "python", "scripts", "tests", "fuzz",
                                                "bench", "ros") or f.endswith("CMakeLists.txt")]
text = {f: open(os.path.join(source, f), encoding="utf-8", errors="replace").read()
        for f in code if os.path.isfile(os.path.join(source, f))}
words = set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", "\n".join(text.values())))
FILE = re.compile(r"[\w./-]+\.(h|cpp|py|sh|md|json|txt|js|launch|cmake)")
EXAMPLES = {"x.h", "x.cpp", "x_test.cpp"}  # COLMAP's naming, as the doc explains it


def where(name):
    """The tree's files that `name` (a path or its tail) may be."""
    return [f for f in files if f == name or f.endswith("/" + name)]


failures = []
for match in re.finditer(r"`([^`\n]+)`(?:\s*\(`([^`\n]+)`\))?", doc):
    name, in_file = match.group(1), match.group(2)
    line = doc.count("\n", 0, match.start()) + 1
    if name in EXAMPLES:
        continue
    if FILE.fullmatch(name):
        if not where(name):
            failures.append(f"docs/architecture.md:{line}: the file `{name}` is not in the tree")
        continue
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_:]*", name):
        continue  # a command line, an option, a value
    ident = name.split("::")[-1]
    if in_file and FILE.fullmatch(in_file):
        holders = where(in_file)
        if holders and not any(re.search(r"\b" + re.escape(ident) + r"\b", text.get(f, ""))
                               for f in holders):
            failures.append(f"docs/architecture.md:{line}: `{name}` is not in `{in_file}`")
    elif ident not in words and not where(name):
        failures.append(f"docs/architecture.md:{line}: `{name}` is named nowhere in the code")

for f in failures:
    print("FAIL " + f)
print(f"{len(failures)} failure(s)")
sys.exit(1 if failures else 0)
