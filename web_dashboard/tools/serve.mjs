// A read-only static HTTP server on 127.0.0.1 for the dashboard and its logs (`felis dashboard
// --serve` runs it). GET and HEAD only, nothing outside --root, no directory listings; single
// byte ranges (Range: bytes=a-b), so that the dashboard reads a large log by its index.
//   node tools/serve.mjs --root <dir> [--port N (0: any free port)] [--open <path?query>]
// Prints "serving <root> read-only at http://127.0.0.1:<port>/" and the URL to open, then serves
// until SIGINT/SIGTERM.
import { createReadStream } from "node:fs";
import { realpath, stat } from "node:fs/promises";
import http from "node:http";
import path from "node:path";

const args = process.argv.slice(2);
const option = (name, fallback) => {
  const i = args.indexOf(name);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : fallback;
};
if (args.includes("--help") || !option("--root")) {
  console.log("usage: serve.mjs --root <dir> [--port N] [--open <path>]\nServes <dir> read-only on 127.0.0.1.");
  process.exit(args.includes("--help") ? 0 : 2);
}
const root = await realpath(option("--root"));
const port = Number(option("--port", "8080"));
if (!Number.isInteger(port) || port < 0 || port > 65535) {
  console.error(`serve.mjs: --port ${option("--port")}: not a port number (0-65535)`);
  process.exit(2);
}
const open = option("--open", "");

const TYPES = {
  ".html": "text/html; charset=utf-8",
  ".js": "text/javascript; charset=utf-8",
  ".mjs": "text/javascript; charset=utf-8",
  ".css": "text/css; charset=utf-8",
  ".json": "application/json",
  ".png": "image/png",
  ".svg": "image/svg+xml",
  ".mcap": "application/octet-stream",
};

async function resolve(urlPath) {
  let rel;
  try {
    rel = decodeURIComponent(urlPath);
  } catch {
    return null;
  }
  let file = path.resolve(root, "." + rel);
  if (file !== root && !file.startsWith(root + path.sep)) return null;
  let st = await stat(file).catch(() => null);
  if (st?.isDirectory()) {
    file = path.join(file, "index.html");
    st = await stat(file).catch(() => null);
  }
  if (!st?.isFile()) return null;
  const real = await realpath(file);  // no symlinks out of the root either
  if (real !== root && !real.startsWith(root + path.sep)) return null;
  return { file: real, size: st.size };
}

const server = http.createServer(async (req, res) => {
  if (req.method !== "GET" && req.method !== "HEAD") {
    res.writeHead(405, { Allow: "GET, HEAD" }).end();
    return;
  }
  const url = new URL(req.url, "http://127.0.0.1");
  const found = await resolve(url.pathname);
  if (!found) {
    res.writeHead(404, { "Content-Type": "text/plain" }).end(`not found: ${url.pathname}\n`);
    return;
  }
  const headers = {
    "Content-Type": TYPES[path.extname(found.file).toLowerCase()] ?? "application/octet-stream",
    "Cache-Control": "no-cache",
    "Accept-Ranges": "bytes",
  };
  const range = /^bytes=(\d*)-(\d*)$/.exec(req.headers.range ?? "");
  if (range && (range[1] || range[2])) {
    // bytes=a-b, bytes=a- (to the end), bytes=-n (the last n bytes)
    const start = range[1] ? Number(range[1]) : Math.max(0, found.size - Number(range[2]));
    const end = range[1] && range[2] ? Math.min(Number(range[2]), found.size - 1) : found.size - 1;
    if (start > end || start >= found.size) {
      res.writeHead(416, { ...headers, "Content-Range": `bytes */${found.size}` }).end();
      return;
    }
    res.writeHead(206, { ...headers, "Content-Length": end - start + 1, "Content-Range": `bytes ${start}-${end}/${found.size}` });
    if (req.method === "HEAD") res.end();
    else createReadStream(found.file, { start, end }).pipe(res);
    return;
  }
  res.writeHead(200, { ...headers, "Content-Length": found.size });
  if (req.method === "HEAD") res.end();
  else createReadStream(found.file).pipe(res);
});

server.on("error", (e) => {
  console.error(`serve.mjs: cannot listen on 127.0.0.1:${port}: ${e.message}`);
  process.exit(1);
});
server.listen(port, "127.0.0.1", () => {
  const actual = server.address().port;
  console.log(`serving ${root} read-only at http://127.0.0.1:${actual}/`);
  if (open) console.log(`open http://127.0.0.1:${actual}/${open}`);
});
for (const signal of ["SIGINT", "SIGTERM"]) process.on(signal, () => {
  server.close(() => process.exit(0));
  server.closeAllConnections();
});
