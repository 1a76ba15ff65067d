"""Run `pendulum console` on a real pty, arm and start it, then close the pty's master side
(the terminal goes away, as when tmux or an SSH session is killed) — without redirecting
stderr. Prints one JSON line: the exit status and the summary the console wrote.

usage: pty_hangup.py PENDULUM SUMMARY.json
"""
import fcntl, json, os, pty, select, struct, sys, termios, time

def read_until(fd, needle, timeout_s):
    buf, end = b"", time.time() + timeout_s
    while time.time() < end:
        r, _, _ = select.select([fd], [], [], 0.05)
        if r:
            try:
                chunk = os.read(fd, 65536)
            except OSError:
                break
            if not chunk:
                break
            buf += chunk
            if needle in buf:
                return True
    return False

exe, summary = sys.argv[1], sys.argv[2]
pid, fd = pty.fork()
if pid == 0:
    fcntl.ioctl(0, termios.TIOCSWINSZ, struct.pack("HHHH", 30, 100, 0, 0))
    os.environ["TERM"] = "xterm-256color"
    os.execv(exe, [exe, "console", "--summary", summary])
seen = read_until(fd, b"DISARMED", 20)
for key in (b"a", b"s"):
    os.write(fd, key)
    time.sleep(0.2)
running = read_until(fd, b"RUNNING", 5)
os.close(fd)  # the terminal goes away
deadline = time.time() + 30
status = None
while time.time() < deadline:
    done, st = os.waitpid(pid, os.WNOHANG)
    if done:
        status = st
        break
    time.sleep(0.02)
if status is None:
    os.kill(pid, 9)
    os.waitpid(pid, 0)
out = {"seen": seen, "running": running, "exited": status is not None}
if status is not None:
    out["signal"] = os.WTERMSIG(status) if os.WIFSIGNALED(status) else None
    out["code"] = os.WEXITSTATUS(status) if os.WIFEXITED(status) else None
try:
    out["summary"] = json.load(open(summary))
except Exception as e:
    out["summary"] = None
    out["summary_error"] = str(e)
print(json.dumps(out))
