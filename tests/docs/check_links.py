#!/usr/bin/env python3
"""Every relative link and anchor in the repository's Markdown files resolves.

For each Markdown file under SOURCE_DIR (build folders, site/, node_modules/ and .git/ left out) this
checks every inline link and image `[text](target)` and every reference definition `[id]: target`
outside code:
  - a target with a scheme (https:, mailto:, ...) is external and not fetched (CI has no network);
  - any other target must name an existing file or folder, relative to the linking file;
  - an anchor (`page.md#anchor`, or `#anchor` on the same page) must be a heading of that page or an
    explicit `id`/`name` attribute in its HTML. A heading's anchor must be the same under MkDocs's
    slugs (Python-Markdown's toc extension, which builds the site) and GitHub's (which renders the
    READMEs), so that the link works in both places. MkDocs itself checks no anchors.
Exit 0 when every link resolves; otherwise one line per broken link (file:line: ...) and exit 1.
Usage: check_links.py SOURCE_DIR | --self-test
"""
import os
import re
import sys
import unicodedata

SKIP_DIRS = {".git", "site", "node_modules", "runs", "out", "studies", "__pycache__"}

FENCE = re.compile(r"^\s*(```|~~~)")
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
INLINE_LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*<?([^)\s>]*)>?(?:\s+\"[^\"]*\")?\s*\)")
REFERENCE = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s+.*)?$")
HTML_ID = re.compile(r"""<[^>]*\s(?:id|name)\s*=\s*["']([^"']+)["']""")
SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:")


def markdown_files(source):
    for dirpath, dirnames, files in os.walk(source):
        dirnames[:] = sorted(d for d in dirnames if d not in SKIP_DIRS and not d.startswith("build"))
        for name in sorted(files):
            if name.endswith(".md"):
                yield os.path.join(dirpath, name)


def prose_lines(text):
    """(line number, line) for every line outside fenced code blocks."""
    fenced = None
    for number, line in enumerate(text.split("\n"), 1):
        m = FENCE.match(line)
        if m:
            if fenced is None:
                fenced = m.group(1)
            elif m.group(1) == fenced:
                fenced = None
            continue
        if fenced is None:
            yield number, line


def strip_code_spans(line):
    return re.sub(r"(`+)(.+?)\1", lambda m: " " * len(m.group(0)), line)


def heading_text(raw):
    """A heading's text as a renderer sees it: code spans kept, links and emphasis reduced to text."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", raw)
    text = re.sub(r"<[^>]+>", "", text)
    text = re.sub(r"(`+)(.+?)\1", r"\2", text)
    text = re.sub(r"(\*\*|__|\*|_)(\S.*?\S|\S)\1", r"\2", text)
    return text.replace("\\", "")


def mkdocs_slug(text):
    """Python-Markdown's toc.slugify (MkDocs's default)."""
    value = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode("ascii")
    value = re.sub(r"[^\w\s-]", "", value).strip().lower()
    return re.sub(r"[-\s]+", "-", value)


def github_slug(text):
    """GitHub's heading anchors: lower case, punctuation dropped, each space a hyphen."""
    value = re.sub(r"[^\w\- ]", "", text.strip().lower())
    return value.replace(" ", "-")


def anchors(path):
    """The anchors a link into `path` may use: headings whose two slugs agree, and explicit ids."""
    with open(path, encoding="utf-8") as f:
        text = f.read()
    found = set()
    seen_mkdocs, seen_github = {}, {}
    for _, line in prose_lines(text):
        for m in HTML_ID.finditer(line):
            found.add(m.group(1))
        m = HEADING.match(line)
        if not m:
            continue
        title = heading_text(m.group(2))
        slugs = []
        for slug, seen, suffix in ((mkdocs_slug(title), seen_mkdocs, "_"), (github_slug(title), seen_github, "-")):
            count = seen.get(slug, 0)
            seen[slug] = count + 1
            slugs.append(slug if count == 0 else f"{slug}{suffix}{count}")
        if slugs[0] == slugs[1]:
            found.add(slugs[0])
    return found


def links(path):
    """(line number, target) for every link outside code in a Markdown file."""
    with open(path, encoding="utf-8") as f:
        text = f.read()
    for number, line in prose_lines(text):
        line = strip_code_spans(line)
        for m in INLINE_LINK.finditer(line):
            yield number, m.group(1)
        m = REFERENCE.match(line)
        if m:
            yield number, m.group(1)


def run(source):
    problems = []
    cache = {}
    count = 0
    for path in markdown_files(source):
        rel = os.path.relpath(path, source).replace(os.sep, "/")
        for number, target in links(path):
            if not target or SCHEME.match(target) or target.startswith("//"):
                continue
            count += 1
            file_part, _, anchor = target.partition("#")
            resolved = os.path.normpath(os.path.join(os.path.dirname(path), file_part)) if file_part else path
            if not os.path.exists(resolved):
                problems.append(f"{rel}:{number}: link to {target}: no such file")
                continue
            if anchor:
                if not resolved.endswith(".md") or os.path.isdir(resolved):
                    problems.append(f"{rel}:{number}: link to {target}: an anchor into a file that is not Markdown")
                    continue
                if resolved not in cache:
                    cache[resolved] = anchors(resolved)
                if anchor not in cache[resolved]:
                    problems.append(f"{rel}:{number}: link to {target}: no heading or id '{anchor}' there "
                                    f"(with the same anchor on MkDocs and GitHub)")
    return problems, count


def self_test():
    """A tree with two broken links, a broken anchor and an anchor that differs between the two
    renderers must give exactly those four problems; the good links, code and external links none."""
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        os.makedirs(os.path.join(tmp, "docs"))
        with open(os.path.join(tmp, "docs", "page.md"), "w", encoding="utf-8") as f:
            f.write("# Page\n\n## Volume constraint\n\n## `[[body]]` — exactly two\n\n"
                    "<a id=\"explicit\"></a>\n\n## Twice\n\n## Twice\n")
        with open(os.path.join(tmp, "README.md"), "w", encoding="utf-8") as f:
            f.write("[good](docs/page.md) [good anchor](docs/page.md#volume-constraint)\n"
                    "[explicit](docs/page.md#explicit) [external](https://example.org/x.md#y)\n"
                    "[second of two](docs/page.md#twice)\n"
                    "```\n[in code](docs/missing.md)\n```\n"
                    "`[in a code span](docs/missing.md)`\n"
                    "[missing file](docs/missing.md)\n"
                    "[missing anchor](docs/page.md#no-such-heading)\n"
                    "[renderers differ](docs/page.md#body-exactly-two)\n"
                    "[ref]: docs/also_missing.md\n")
        problems, _ = run(tmp)
        got = sorted(p.split(": link to ")[0] + " " + p.split(": link to ")[1].split(":")[0] for p in problems)
        expected = sorted(["README.md:8 docs/missing.md", "README.md:9 docs/page.md#no-such-heading",
                           "README.md:10 docs/page.md#body-exactly-two", "README.md:11 docs/also_missing.md"])
        if got != expected:
            print(f"check_links self-test: expected {expected}, got {got}")
            return 1
    print("check_links self-test: the four planted broken links were found, nothing else")
    return 0


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--self-test":
        return self_test()
    source = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
    problems, count = run(source)
    for p in problems:
        print(p)
    print(f"check_links: {count} relative links, {len(problems)} broken")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
