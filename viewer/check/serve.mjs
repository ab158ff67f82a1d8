// A static server on 127.0.0.1 for the viewer check. The remote-file data source reads the
// MCAP with HTTP range requests, so /r/<i>/data/record.mcap answers them.
import { createServer } from "node:http";
import { createReadStream, statSync } from "node:fs";
import { extname, join, normalize } from "node:path";
import { fileURLToPath } from "node:url";

const here = fileURLToPath(new URL(".", import.meta.url));
const types = {
  ".html": "text/html; charset=utf-8",
  ".js": "text/javascript; charset=utf-8",
  ".json": "application/json",
  ".css": "text/css; charset=utf-8",
  ".svg": "image/svg+xml",
  ".ttf": "font/ttf",
  ".woff": "font/woff",
  ".wasm": "application/wasm",
  ".png": "image/png",
  ".woff2": "font/woff2",
  ".mcap": "application/octet-stream",
};

/**
 * Maps a URL path to a file, or undefined: the Foxglove host page of record `i` at
 * /r/<i>/ and its data under /r/<i>/data/, vendored React, the studio bundle, and (when
 * `files.lichtblick` names its folder) the Lichtblick web build under /lichtblick/.
 */
function resolve(path, files) {
  const record = /^\/r\/(\d+)\/(|index\.html|data\/record\.mcap|data\/layout\.json)$/.exec(path);
  if (record) {
    const r = files.records[Number(record[1])];
    if (!r) return undefined;
    if (record[2] === "data/record.mcap") return r.mcap;
    if (record[2] === "data/layout.json") return r.layout;
    return join(here, "host.html");
  }
  if (path === "/host.js") return join(here, "host.js");
  if (path === "/vendor/react.js") return join(here, "node_modules/react/umd/react.production.min.js");
  if (path === "/vendor/react-dom.js") return join(here, "node_modules/react-dom/umd/react-dom.production.min.js");
  if (files.lichtblick && (path === "/lichtblick" || path.startsWith("/lichtblick/"))) {
    const rel = normalize(path.slice("/lichtblick/".length) || "index.html");
    if (rel.startsWith("..")) return undefined;
    return join(files.lichtblick, rel);
  }
  if (path.startsWith("/studio/")) {
    const rel = normalize(path.slice("/studio/".length));
    if (rel.startsWith("..")) return undefined;
    return join(here, "node_modules/@foxglove/studio-base/assets", rel);
  }
  return undefined;
}

/** Starts the server on a free port; resolves to { server, origin, requests }. */
export function serve(files) {
  const requests = [];
  const server = createServer((req, res) => {
    const url = new URL(req.url, "http://127.0.0.1");
    if (url.pathname === "/favicon.ico") {
      res.writeHead(204).end();
      return;
    }
    const file = resolve(url.pathname, files);
    let size;
    try {
      size = file && statSync(file).isFile() ? statSync(file).size : undefined;
    } catch {
      size = undefined;
    }
    requests.push({ path: url.pathname, status: size === undefined ? 404 : 200 });
    if (size === undefined) {
      res.writeHead(404).end();
      return;
    }
    const headers = {
      "Content-Type": types[extname(file)] ?? "application/octet-stream",
      "Accept-Ranges": "bytes",
      // The viewers' code is the same for every record and is cached by the browser; a
      // record and its layout are read afresh each time.
      "Cache-Control": url.pathname.startsWith("/r/") ? "no-store" : "max-age=3600",
    };
    const range = /^bytes=(\d*)-(\d*)$/.exec(req.headers.range ?? "");
    if (range) {
      const start = range[1] === "" ? size - Number(range[2]) : Number(range[1]);
      const end = range[1] === "" || range[2] === "" ? size - 1 : Math.min(Number(range[2]), size - 1);
      if (start > end || start >= size) {
        res.writeHead(416, { "Content-Range": `bytes */${size}` }).end();
        return;
      }
      res.writeHead(206, { ...headers, "Content-Range": `bytes ${start}-${end}/${size}`, "Content-Length": end - start + 1 });
      if (req.method === "HEAD") return res.end();
      createReadStream(file, { start, end }).pipe(res);
      return;
    }
    res.writeHead(200, { ...headers, "Content-Length": size });
    if (req.method === "HEAD") return res.end();
    createReadStream(file).pipe(res);
  });
  return new Promise((ok) => {
    server.listen(0, "127.0.0.1", () => {
      ok({ server, origin: `http://127.0.0.1:${server.address().port}`, requests });
    });
  });
}
