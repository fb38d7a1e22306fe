"""Where a measured document came from: the commit it ran on, the files changed since, the command and the
date, for the header that every generated document in doc/ carries."""
import datetime
import os
import shlex
import subprocess


def code_state(repo):
    """Commit of *repo* (short hash), its changed files under py/, pkg/ and scripts/ (modified, added or new),
    and where msflow was imported from (an installed copy can differ from the checkout)."""
    def git(*args):
        try:
            return subprocess.run(["git", "-C", repo] + list(args), stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                  timeout=20).stdout.decode().rstrip()  # not lstrip: porcelain starts with a space
        except (OSError, subprocess.SubprocessError):
            return ""
    import msflow
    return {"commit": git("rev-parse", "--short", "HEAD").strip(),
            "modified": [line[3:] for line in git("status", "--porcelain", "--", "py", "pkg", "scripts").splitlines()],
            "msflow_from": os.path.dirname(os.path.abspath(msflow.__file__))}


def header(repo, command):
    """A markdown paragraph naming the commit, the *command* (a list of words, or a string) and today's date."""
    state = code_state(repo)
    words = command if isinstance(command, str) else " ".join(shlex.quote(w) for w in command)
    modified = f" with uncommitted changes to {', '.join(state['modified'])}" if state["modified"] else ""
    return (f"Generated on commit {state['commit'] or 'unknown'}{modified}, {datetime.date.today().isoformat()}, by\n\n"
            f"    {words}\n")
