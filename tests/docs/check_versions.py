#!/usr/bin/env python3
"""Fails when a document, the header or a binding is behind the library's version.

The library's version is the one of `project(cloudsky VERSION M.m.p ...)` in CMakeLists.txt.
Checked against it (every mismatch printed as file:line: message; exit status 1 on any):

- cloudsky.h: CSK_HEADER_VERSION_MAJOR / _MINOR / _PATCH; its change list (the comment just
  above CSK_HEADER_VERSION_MAJOR) mentions "M.m.p" and no newer version.
- find_package(cloudsky X.Y[.Z]) in README.md, the other documents, the CMake package's config
  and the install test's consumer: X.Y is the library's major.minor (a patch, if given, no
  newer than the library's). README.md and the consumer must have one.
- The soname named in the documents (libcloudsky.so.N...): before 1.0 major.minor, from 1.0
  the major (or the whole version).
- The Python package: pyproject.toml's version, and every version constant written in the
  package's modules (NAME_WITH_VERSION = "M.m.p" or (M, m, p)).
- docs/architecture.md: mentions "M.m"; its Versions bullet has a change-list entry
  (`  - M.m.p ...`) for the library's version, and mentions every version of the header's
  change list and every extension struct the public headers chain (a `next` field commented
  "NULL, or a csk_..."), csk_vk_scene at least.
- No document says that a version that has extension structs "defines none" (or "defines no
  extension structs"), and none says "the library is X.Y" of another version.

Standard library only. Usage: check_versions.py <repository root>
"""
import os
import re
import sys

# The first version with an extension struct (csk_vk_scene, chained to csk_frame.next).
FIRST_EXTENSION_VERSION = (0, 2, 1)

VERSION_RE = re.compile(r"(?<![\w.])(\d+)\.(\d+)\.(\d+)(?![\w.]*\d)")


class Checker:
    def __init__(self, root):
        self.root = root
        self.errors = []

    def read(self, rel_path, required=True):
        path = os.path.join(self.root, rel_path)
        try:
            with open(path, encoding="utf-8") as f:
                return f.read()
        except OSError as e:
            if required:
                self.error(rel_path, 0, "cannot be read: %s" % e.strerror)
            return None

    def error(self, rel_path, line, message):
        self.errors.append("%s:%d: %s" % (rel_path, line, message))


def line_of(text, index):
    return text.count("\n", 0, index) + 1


def fmt(v):
    return ".".join(str(x) for x in v)


def documents(root):
    """README.md, DEVELOPERS.md, docs/*.md and every README under bindings/ (relative paths)."""
    out = [p for p in ("README.md", "DEVELOPERS.md") if os.path.isfile(os.path.join(root, p))]
    docs = os.path.join(root, "docs")
    if os.path.isdir(docs):
        out += sorted("docs/" + n for n in os.listdir(docs) if n.endswith(".md"))
    for dirpath, dirnames, filenames in os.walk(os.path.join(root, "bindings")):
        dirnames[:] = sorted(d for d in dirnames if not d.startswith(".") and d not in ("build", "__pycache__"))
        for n in sorted(filenames):
            if n.upper().startswith("README"):
                out.append(os.path.relpath(os.path.join(dirpath, n), root))
    return out


def main(argv):
    if len(argv) != 2:
        print("usage: check_versions.py <repository root>", file=sys.stderr)
        return 2
    root = os.path.abspath(argv[1])
    c = Checker(root)

    # ---- the library's version ----------------------------------------------------------
    cmake = c.read("CMakeLists.txt")
    m = cmake and re.search(r"project\(\s*cloudsky\s+VERSION\s+(\d+)\.(\d+)\.(\d+)", cmake)
    if not m:
        c.error("CMakeLists.txt", 0, "no project(cloudsky VERSION M.m.p ...) line")
        print("\n".join(c.errors))
        return 1
    version = tuple(int(x) for x in m.groups())
    major, minor, patch = version
    mm = "%d.%d" % (major, minor)
    full = fmt(version)

    # ---- cloudsky.h ---------------------------------------------------------------------
    header_path = "libcloudsky/include/cloudsky/cloudsky.h"
    header = c.read(header_path)
    change_list_versions = []
    if header:
        for name, want in (("MAJOR", major), ("MINOR", minor), ("PATCH", patch)):
            d = re.search(r"^#define CSK_HEADER_VERSION_%s\s+(\d+)\s*$" % name, header, re.M)
            if not d:
                c.error(header_path, 0, "no #define CSK_HEADER_VERSION_%s" % name)
            elif int(d.group(1)) != want:
                c.error(header_path, line_of(header, d.start()),
                        "CSK_HEADER_VERSION_%s is %s, the library (CMakeLists.txt) is %s" % (name, d.group(1), full))
        d = re.search(r"^#define CSK_HEADER_VERSION_MAJOR", header, re.M)
        start = header.rfind("/*", 0, d.start()) if d else -1
        end = header.find("*/", start) if start >= 0 else -1
        if start < 0 or end < 0 or end > d.start() or header[end + 2:d.start()].strip():
            c.error(header_path, line_of(header, d.start()) if d else 0,
                    "no change-list comment just above #define CSK_HEADER_VERSION_MAJOR")
        else:
            block = header[start:end]
            first = line_of(header, start)
            for v in VERSION_RE.finditer(block):
                ver = tuple(int(x) for x in v.groups())
                change_list_versions.append(ver)
                if ver > version:
                    c.error(header_path, first + block.count("\n", 0, v.start()),
                            "the change list names %s, newer than the library (%s)" % (fmt(ver), full))
            if version not in change_list_versions:
                c.error(header_path, first, "the change list above CSK_HEADER_VERSION_MAJOR does not mention %s "
                        "(the library's version, CMakeLists.txt)" % full)

    # ---- find_package(cloudsky X.Y) -----------------------------------------------------
    docs = documents(root)
    find_package_files = docs + ["cmake/cloudskyConfig.cmake.in", "tests/install/consumer/CMakeLists.txt"]
    must_have = {"README.md", "tests/install/consumer/CMakeLists.txt"}
    for rel_path in find_package_files:
        text = c.read(rel_path, required=rel_path in must_have)
        if text is None:
            continue
        found = False
        for f in re.finditer(r"find_package\(\s*cloudsky(?:\s+(\d+)\.(\d+)(?:\.(\d+))?)?", text):
            found = True
            if f.group(1) is None:
                continue  # no version asked
            want = (int(f.group(1)), int(f.group(2)))
            asked_patch = int(f.group(3)) if f.group(3) else 0
            if want != (major, minor) or asked_patch > patch:
                c.error(rel_path, line_of(text, f.start()),
                        "find_package(cloudsky %s ...): the library is %s (find_package must name %s%s)"
                        % (".".join(g for g in f.groups() if g), full, mm,
                           ", and no newer patch" if f.group(3) else ""))
        if rel_path in must_have and not found:
            c.error(rel_path, 0, "no find_package(cloudsky %s ...)" % mm)

    # ---- the soname, in the documents ---------------------------------------------------
    soname = mm if major == 0 else str(major)
    for rel_path in docs:
        text = c.read(rel_path, required=False) or ""
        for s in re.finditer(r"libcloudsky\.so\.(\d+(?:\.\d+){0,2})(?![\w.]*\d)", text):
            named = s.group(1)
            if named not in (soname, full):
                c.error(rel_path, line_of(text, s.start()),
                        "names libcloudsky.so.%s; the library's soname is libcloudsky.so.%s (%s)"
                        % (named, soname, full))

    # ---- the Python package -------------------------------------------------------------
    py_root = "bindings/python"
    pyproject = c.read(py_root + "/pyproject.toml")
    if pyproject:
        section = re.search(r"^\[project\]\s*$(.*?)(?=^\[|\Z)", pyproject, re.M | re.S)
        v = section and re.search(r"^version\s*=\s*[\"']([^\"']*)[\"']", section.group(1), re.M)
        if not v:
            c.error(py_root + "/pyproject.toml", 0, "no version in [project]")
        elif v.group(1) != full:
            c.error(py_root + "/pyproject.toml", line_of(pyproject, section.start(1) + v.start()),
                    "version is %s, the library is %s" % (v.group(1), full))
    constant_re = re.compile(r"^\s*(\w*VERSION\w*)\s*(?::\s*\w+\s*)?=\s*(?:[\"'](\d+\.\d+\.\d+)[\"']|"
                             r"\(\s*(\d+)\s*,\s*(\d+)\s*,\s*(\d+)\s*\))", re.M | re.I)
    for dirpath, dirnames, filenames in os.walk(os.path.join(root, py_root)):
        dirnames[:] = sorted(d for d in dirnames if not d.startswith(".") and d not in ("build", "__pycache__"))
        for n in sorted(filenames):
            if not n.endswith(".py"):
                continue
            rel_path = os.path.relpath(os.path.join(dirpath, n), root)
            text = c.read(rel_path) or ""
            for k in constant_re.finditer(text):
                named = k.group(2) or "%s.%s.%s" % k.group(3, 4, 5)
                if named != full:
                    c.error(rel_path, line_of(text, k.start(1)),
                            "%s is %s, the library is %s" % (k.group(1), named, full))

    # ---- docs/architecture.md's Versions bullet -----------------------------------------
    arch_path = "docs/architecture.md"
    arch = c.read(arch_path)
    if arch:
        if not re.search(r"(?<![\w.])%s(?![\d])" % re.escape(mm), arch):
            c.error(arch_path, 0, "does not mention %s (the library's major.minor)" % mm)
        b = re.search(r"^- \*\*Versions[^*]*\*\*", arch, re.M)
        if not b:
            c.error(arch_path, 0, "no Versions bullet (a line starting `- **Versions`)")
        else:
            nxt = re.search(r"^(?:- |#|\s*$)", arch[b.end():], re.M)
            bullet_end = b.end() + nxt.start() if nxt else len(arch)
            bullet = arch[b.start():bullet_end]
            bline = line_of(arch, b.start())
            bullet_versions = {tuple(int(x) for x in v.groups()) for v in VERSION_RE.finditer(bullet)}
            entry = re.search(r"^\s+- %s(?![\w.]*\d)" % re.escape(full), bullet, re.M)
            if not entry:
                c.error(arch_path, bline, "the Versions bullet's change list has no entry (a line `  - %s ...`) for "
                        "the library's version" % full)
            for ver in sorted(set(change_list_versions)):
                if ver not in bullet_versions:
                    c.error(arch_path, bline, "the Versions bullet does not mention %s, which cloudsky.h's change "
                            "list names" % fmt(ver))
            chained = {"csk_vk_scene"}
            include_dir = os.path.join(root, "libcloudsky/include/cloudsky")
            for n in sorted(os.listdir(include_dir)) if os.path.isdir(include_dir) else []:
                if n.endswith(".h"):
                    text = c.read("libcloudsky/include/cloudsky/" + n) or ""
                    chained |= set(re.findall(r"const\s+void\s*\*\s*next;\s*/\*\s*NULL,\s*or\s+an?\s+(csk_\w+)", text))
            for s in sorted(chained):
                if not re.search(r"\b%s\b" % s, bullet):
                    c.error(arch_path, bline, "the Versions bullet does not name the extension struct %s (chained in "
                            "the public headers)" % s)

    # ---- "defines none", "the library is X.Y" -------------------------------------------
    none_re = re.compile(r"(?:(\d+)\.(\d+)(?:\.(\d+))?\s+)?defines\s+(?:none|no\s+extension)", re.I)
    is_re = re.compile(r"\b(?:the\s+library|cloudsky|libcloudsky)\s+is\s+(?:version\s+)?"
                       r"(\d+)\.(\d+)(?:\.(\d+))?(?![\w.]*\d)", re.I)
    for rel_path in docs:
        text = c.read(rel_path, required=False) or ""
        for n in none_re.finditer(text):
            if n.group(1) is None:
                claim = "the current version"
                wrong = version >= FIRST_EXTENSION_VERSION
            elif n.group(3) is None:  # M.m: every patch of that minor
                said = (int(n.group(1)), int(n.group(2)))
                claim = "%d.%d" % said
                wrong = said >= FIRST_EXTENSION_VERSION[:2]
            else:
                said = tuple(int(x) for x in n.group(1, 2, 3))
                claim = fmt(said)
                wrong = said >= FIRST_EXTENSION_VERSION
            if wrong:
                c.error(rel_path, line_of(text, n.start()),
                        "says %s defines no extension structs (\"%s\"); since %s the headers define some (csk_vk_scene)"
                        % (claim, " ".join(n.group(0).split()), fmt(FIRST_EXTENSION_VERSION)))
        for i in is_re.finditer(text):
            said = i.group(1, 2) if i.group(3) is None else i.group(1, 2, 3)
            if ".".join(said) not in (mm, full):
                c.error(rel_path, line_of(text, i.start()),
                        "says \"%s\", the library is %s" % (" ".join(i.group(0).split()), full))

    if c.errors:
        print("\n".join(c.errors))
        print("check_versions: %d mismatch(es) with the library's version %s (CMakeLists.txt)" % (len(c.errors), full))
        return 1
    print("check_versions: the header, the documents and the bindings agree with the library's version %s" % full)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
