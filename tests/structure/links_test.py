"""Every relative link, image and repository path that README.md and docs/*.md name exists: a
reader who follows one lands on a file, not a 404.

Checked: Markdown links and images `[..](target)`, HTML `src="target"`, both relative to the page;
and code spans that name a path under one of the repository's top-level folders (`engine/...`,
`scenes/quick/loose.toml`), relative to the repository. Placeholders (`DIR/...`), wildcards and
brace lists are not paths and are left alone.

usage: links_test.py REPOSITORY
"""
import glob
import os
import re
import sys

LINK = re.compile(r"\]\(([^)\s]+)\)|src=\"([^\"]+)\"")
CODE = re.compile(r"`([^`\s]+)`")
SKIP = re.compile(r"[*{}<>$]|\.\.\.")


def top_folders(repo):
    return {e for e in os.listdir(repo) if os.path.isdir(os.path.join(repo, e)) and not e.startswith(".")
            and e not in ("build", "runs")} | {".ci"}


def problems(repo, page):
    text = open(page, encoding="utf-8").read()
    here = os.path.dirname(page)
    folders = top_folders(repo)
    found = []
    for m in LINK.finditer(text):
        target = (m.group(1) or m.group(2)).split("#")[0]
        if not target or re.match(r"[a-z]+:", target):
            continue
        if not os.path.exists(os.path.normpath(os.path.join(here, target))):
            found.append(f"link {target}")
    for m in CODE.finditer(text):
        token = m.group(1).rstrip(".,;:")
        if "/" not in token or SKIP.search(token) or token.split("/")[0] not in folders:
            continue
        path = os.path.join(repo, token)
        if not (os.path.exists(path) or glob.glob(path + ".*")):  # `engine/runner` names runner.*
            found.append(f"path {token}")
    return found


def main(repo):
    pages = [os.path.join(repo, "README.md")] + sorted(glob.glob(os.path.join(repo, "docs", "*.md")))
    failed = False
    for page in pages:
        for p in problems(repo, page):
            print(f"{os.path.relpath(page, repo)}: {p} does not exist")
            failed = True
    if failed:
        sys.exit(1)
    print(f"links_test: passed ({len(pages)} pages)")


if __name__ == "__main__":
    main(*sys.argv[1:])
