"""serve.py DIR OUT - a static server over DIR (on 127.0.0.1, a free port, written to
OUT.port) that also takes one POST (to any path): it writes the body to OUT and exits.  The
page test and bench/web.sh use it to get a result out of a Chromium that runs in real time
(timing and playback need real time: no --virtual-time-budget)."""
import functools
import http.server
import socketserver
import sys

root, out = sys.argv[1], sys.argv[2]


class Handler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass

    def do_POST(self):
        body = self.rfile.read(int(self.headers["Content-Length"]))
        with open(out, "wb") as f:
            f.write(body)
        self.send_response(204)
        self.end_headers()
        raise KeyboardInterrupt  # one result: stop serving


with socketserver.TCPServer(("127.0.0.1", 0), functools.partial(Handler, directory=root)) as s:
    with open(out + ".port", "w") as f:
        f.write(str(s.server_address[1]))
    try:
        s.serve_forever()
    except KeyboardInterrupt:
        pass
