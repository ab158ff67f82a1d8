// The viewer check: opens a stickslip record with the stickslip layout in a real viewer in
// headless Chromium, as a user would, and checks what a user would look at. VIEWER is
// `foxglove` (Foxglove Studio 1.48.0 from npm, opened through its Open connection dialog)
// or `lichtblick` (the Lichtblick web build in the folder LICHTBLICK, opened by URL).
//
//   node check.mjs VIEWER RECORD.mcap LAYOUT.json SCREENSHOT.png [RECORD LAYOUT SCREENSHOT ...]
//
// The records are checked one after another in one browser, each in a page of its own.
// Exit status 0 when every check passes, 1 when one fails (each is printed), 2 on bad
// arguments. Expected values come from the record (read with @mcap/core) and from the
// layout (series colours, the default point), never from numbers written here.
// VIEWER_CHECK_DEBUG=1 prints the player's state changes and subscriptions as they happen.
import { existsSync, readFileSync, writeFileSync, renameSync } from "node:fs";
import puppeteer from "puppeteer-core";
import { serve } from "./serve.mjs";
import { readRecord } from "./record.mjs";
import { components, count, crop, darkened, decodePng, hexToRgb, mask, punch, rows, turbo } from "./pixels.mjs";

const [viewerName, ...paths] = process.argv.slice(2);
const lichtblickDir = process.env.LICHTBLICK;
const checks = [];
for (let i = 0; i + 2 < paths.length; i += 3) checks.push({ mcap: paths[i], layout: paths[i + 1], shot: paths[i + 2] });
if (
  !["foxglove", "lichtblick"].includes(viewerName) ||
  paths.length === 0 ||
  paths.length % 3 !== 0 ||
  !checks.every((c) => existsSync(c.mcap) && existsSync(c.layout)) ||
  (viewerName === "lichtblick" && !(lichtblickDir && existsSync(`${lichtblickDir}/index.html`)))
) {
  console.error(
    "usage: [LICHTBLICK=DIR] node check.mjs foxglove|lichtblick RECORD.mcap LAYOUT.json SCREENSHOT.png [RECORD LAYOUT SCREENSHOT ...] (records and layouts must exist; lichtblick needs LICHTBLICK)",
  );
  process.exit(2);
}
const chromium = process.env.CHROMIUM ?? "/usr/bin/chromium";
// Generous: the two viewers run side by side on two cores, and each takes a minute or more
// there to preload the plotted topics of the Fig. 3 record. A passing check never waits for it.
const timeoutMs = Number(process.env.VIEWER_CHECK_TIMEOUT ?? 180000);
/** The regular point of the issue, (i, j) = (80, 20). */
const REGULAR = { i: 80, j: 20 };
/** RGB distance within which a pixel counts as a series' colour (anti-aliased edges are lighter). */
const TOLERANCE = 60;
/** Fewest pixels of a series' colour for it to count as drawn. */
const MIN_PIXELS = 40;
/** RGB distance for the map's cells, drawn flat in the class's colour. */
const MAP_TOLERANCE = 30;
/**
 * Alerts Lichtblick raises for a stickslip record, each explained: the trajectory topics
 * carry 150 points' samples interleaved, 1000 messages per second of log time, above its
 * 60 Hz warning for live robot topics. Nothing is dropped; the plots draw every sample.
 */
const EXPECTED_ALERTS = ["High frequency topics detected"];
const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));

// What the helpers below read of the record under check: set by `checkRecord` for each.
let layout, point, record, spec, panelIds, results, started, base;

const { server, origin } = await serve({ records: checks, lichtblick: lichtblickDir });
const viewer = viewerName === "foxglove" ? foxglove() : lichtblick();
// One browser for every record: the viewer's bundle is fetched and compiled once and then
// comes from the browser's cache, while each record gets a new page and an empty storage
// (below), as a user who opens the viewer afresh.
const browser = await puppeteer.launch({
  executablePath: chromium,
  headless: true,
  // No background networking: this machine's network is closed, and nothing is fetched
  // but what the server on 127.0.0.1 serves.
  args: [
    "--no-sandbox",
    ...viewer.gl,
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    // WebGL for the 3D panel in software, asked for by name (the silent fallback is deprecated).
    "--enable-unsafe-swiftshader",
    "--window-size=1600,1000",
  ],
  defaultViewport: { width: 1600, height: 1000, deviceScaleFactor: 1 },
});
let failures = 0;
try {
  for (const [i, c] of checks.entries()) {
    console.log(`viewer-check: ${viewerName}: ${c.layout} on ${c.mcap}`);
    failures += await checkRecord(i, c);
  }
} finally {
  await browser.close();
  server.close();
}
process.exit(failures === 0 ? 0 : 1);

/** Checks record `i` of the command line with its layout; returns how many checks failed. */
async function checkRecord(i, { mcap, layout: layoutPath, shot: screenshotPath }) {
  started = Date.now();
  base = `/r/${i}`;
  layout = JSON.parse(readFileSync(layoutPath, "utf8"));
  point = layout.globalVariables.point;
  record = await readRecord(mcap);
  spec = kindSpec();
  panelIds = [];
  (function walk(node) {
    if (typeof node === "string") panelIds.push(node);
    else {
      walk(node.first);
      walk(node.second);
    }
  })(layout.layout);
  results = [];
  const consoleErrors = [];
  const page = await browser.newPage();
  try {
    // Nothing of the previous record's visit stays: no layout, setting or sidebar state.
    const cdp = await page.createCDPSession();
    await cdp.send("Storage.clearDataForOrigin", {
      origin,
      storageTypes: "cookies,file_systems,indexeddb,local_storage,service_workers,cache_storage,websql",
    });
    // The viewer's bundle takes seconds to load on an idle machine and more on a busy one:
    // the page's navigation waits as long as the panels may.
    page.setDefaultNavigationTimeout(timeoutMs);
    page.setDefaultTimeout(timeoutMs);
    page.on("console", (m) => {
      if (m.type() === "error") consoleErrors.push(m.text());
    });
    page.on("pageerror", (e) => consoleErrors.push(`page error: ${e}`));
    page.on("requestfailed", (r) => {
      // The remote-file source cancels the rest of a range read once it has what it needs.
      const cancelled = r.url().endsWith("/data/record.mcap") && r.failure()?.errorText === "net::ERR_ABORTED";
      if (!cancelled) consoleErrors.push(`request failed: ${r.url()} ${r.failure()?.errorText}`);
    });
    if (process.env.VIEWER_CHECK_DEBUG) {
      await page.evaluateOnNewDocument(() => localStorage.setItem("fox.studio-logs-settings", JSON.stringify({ globalLevel: "debug", disabledChannels: [] })));
      page.on("console", (m) => {
        if (/set subscriptions|Start state/.test(m.text())) {
          const at = ((Date.now() - started) / 1000).toFixed(2);
          Promise.all(m.args().map((a) => a.jsonValue().catch(() => "?"))).then((v) =>
            console.log(`     ${at} ${v[0]} ${Array.isArray(v[1]) ? [...new Set(v[1].map((s) => `${s.topic}:${s.preloadType ?? "partial"}`))].join(" ") : ""}`),
          );
        }
      });
    }
    await checkPage(page, screenshotPath);
  } catch (error) {
    report("viewer", false, String(error));
  } finally {
    await page.close();
  }
  report("console", consoleErrors.length === 0, consoleErrors.length === 0 ? "no error" : consoleErrors.slice(0, 5).join(" | "));
  const failed = results.filter((r) => !r.ok);
  console.log(
    `viewer-check (${viewerName}): ${results.length - failed.length} of ${results.length} checks passed in ${((Date.now() - started) / 1000).toFixed(1)} s`,
  );
  return failed.length;
}

function report(name, ok, detail) {
  results.push({ name, ok, detail });
  console.log(`${ok ? "ok  " : "FAIL"} ${viewerName} ${name}: ${detail}`);
}

/** What a user looks at, in the open page: the topics, the problems, every panel, a second point. */
async function checkPage(page, screenshotPath) {
  // One load, as a user's: the record keeps what the message panel and the 3D panel read
  // in the one message of /stickslip/map, which every viewer re-sends to a late panel.
  await viewer.open(page);
  const topicsOk = await poll(() => viewer.topics(page));
  // Every panel shows data; polled while the file preloads, until two rounds a second
  // apart draw the same (a plot still filling in passes early with part of its data).
  let previous = "";
  const panels = await poll(async () => {
    const checks = await checkPanels(page, point);
    const now = checks.map((c) => c.detail).join("\n");
    const settled = now === previous;
    previous = now;
    return { ok: checks.every((c) => c.ok) && settled, detail: checks };
  });
  report("topics", topicsOk.ok, topicsOk.detail);
  // Problems are read once the file has loaded: some appear only while it does.
  const problems = await viewer.problems(page);
  report("problems", problems.ok, problems.detail);
  for (const c of panels.detail) report(c.name, c.ok, c.detail);

  // The picture for the README, with the sidebar closed and the 3D hint dismissed.
  console.log(`     (every panel drawn ${((Date.now() - started) / 1000).toFixed(1)} s after the start)`);
  await viewer.clear(page);
  await sleep(1000);
  await poll(async () => {
    const checks = await checkPanels(page, point);
    return { ok: checks.every((c) => c.ok), detail: checks };
  }, 15000);
  const shot = await page.screenshot({ type: "png" });
  writeFileSync(`${screenshotPath}.tmp`, shot);
  renameSync(`${screenshotPath}.tmp`, screenshotPath);

  // Change the layout variable to a regular point, as a user does in the Variables sidebar.
  if (spec.other !== undefined) {
    await viewer.setPoint(page, spec.other);
    const want = spec.verdict(spec.other);
    const after = await poll(async () => {
      const sep = separation(await snapshot(page));
      const text = await panelText(page, spec.message);
      const shows = want.texts.every((w) => text.includes(w));
      return { ok: sep.ok && shows && !sep.crosses, detail: { sep, shows, text } };
    });
    const { sep, shows, text } = after.detail;
    report(
      `after point = ${spec.other} (${spec.otherName}): message panel`,
      shows,
      shows ? `shows ${want.texts.join(", ")}` : `does not show the new point: ${text.slice(0, 120)}`,
    );
    report(`after point = ${spec.other}: separation far below the threshold`, sep.ok && !sep.crosses, sep.detail);
  }
}

/** Waits until every panel of the layout is on the page. */
async function panelsUp(page) {
  await page.waitForFunction(
    (ids) => ids.every((id) => document.querySelector(`[data-testid="panel-mouseenter-container ${id}"]`)),
    { timeout: timeoutMs },
    panelIds,
  );
}

/** Each topic of the record listed with its schema and count, as `line(topic, schema, count)` writes it. */
async function listsTopics(page, line) {
  const text = await page.evaluate(() => document.body.innerText);
  const missing = [...record.topics].filter(([topic, { schema, count: n }]) => !line(topic, schema, n.toLocaleString("en-US")).test(text));
  return {
    ok: missing.length === 0,
    detail: missing.length === 0 ? `${record.topics.size} topics with their counts` : `missing ${missing.map(([t, c]) => `${t} (${c.count})`).join(", ")}`,
  };
}

/** `t` as a literal inside a regular expression. */
function escape(t) {
  return t.replace(/[.*+?^${}()|[\]\\]/g, "\\$&");
}

/** Types `value` into the input `selector` as one paste (digit by digit would pass through other points). */
async function paste(page, selector, value) {
  const editor = await page.waitForSelector(selector, { timeout: 10000 });
  await editor.click();
  await page.keyboard.down("Control");
  await page.keyboard.press("KeyA");
  await page.keyboard.up("Control");
  await page.keyboard.sendCharacter(String(value));
  await page.keyboard.press("Tab");
}

/**
 * Foxglove Studio 1.48 on the host page, the record opened as a user does once the layout
 * is up: Open connection, Remote file, the URL, Open.
 */
function foxglove() {
  return {
    gl: ["--disable-gpu"],
    async open(page) {
      await page.goto(`${origin}${base}/`);
      await panelsUp(page);
      await clickText(page, "Open connection");
      await clickText(page, "Remote file");
      const field = await page.waitForSelector('input[placeholder="https://example.com/file.bag"]', { timeout: 10000 });
      await field.type(`${origin}${base}/data/record.mcap`);
      await clickText(page, "Open");
    },
    topics: (page) => listsTopics(page, (t, s, n) => new RegExp(`${escape(t)}\\n${escape(s)}\\n${escape(n)}(\\n|$)`)),
    async problems(page) {
      await clickText(page, "Problems");
      await sleep(500);
      const ok = await page.evaluate(() => document.body.innerText.includes("No problems found"));
      await clickText(page, "Topics");
      return { ok, detail: ok ? "the Problems tab says: No problems found" : "the Problems tab lists problems" };
    },
    async clear(page) {
      await page.evaluate(() => document.querySelector('[data-sidebar-key="connection"]')?.click());
      await dismissHint(page);
    },
    async setPoint(page, value) {
      await page.click('[data-sidebar-key="variables"]');
      const key = '[data-testid="global-variable-key-input-point"]';
      await page.waitForSelector(key, { timeout: 10000 });
      const valueBox = '[data-testid^="validated-input"]';
      if (!(await page.$(valueBox))) {
        // Collapsed: the arrow beside the name opens the value editor.
        await page.evaluate((k) => {
          document.querySelector(k).closest("li").querySelector('[data-testid="ArrowDropDownIcon"]').parentElement.click();
        }, key);
      }
      await paste(page, valueBox, value);
    },
  };
}

/** Lichtblick 1.28, the record and the layout opened by one URL, as its documentation says. */
function lichtblick() {
  return {
    gl: ["--use-gl=angle", "--use-angle=swiftshader"],
    async open(page) {
      const url = (p) => encodeURIComponent(`${origin}${p}`);
      await page.goto(`${origin}/lichtblick/?ds=remote-file&ds.url=${url(`${base}/data/record.mcap`)}&layoutUrl=${url(`${base}/data/layout.json`)}`);
      await panelsUp(page);
      await page.click('[data-testid="topics-left"]');
    },
    // The rate is a dash for a record whose messages all have one log time.
    topics: (page) => listsTopics(page, (t, s, n) => new RegExp(`${escape(t)}\\n${escape(s)}\\n([0-9.]+ Hz|—)\\n${escape(n)}(\\n|$)`)),
    async problems(page) {
      await page.click('[data-testid="alerts-left"]');
      await sleep(500);
      const text = await page.evaluate(() => document.querySelector('[data-testid="sidebar-left"]')?.innerText ?? "");
      await page.click('[data-testid="topics-left"]');
      const badge = Number(/Alerts\n(\d+)\n/.exec(text)?.[1] ?? 0);
      const listed = EXPECTED_ALERTS.filter((a) => text.includes(a));
      const ok = badge === listed.length;
      return {
        ok,
        detail: ok
          ? `the Alerts tab lists ${badge === 0 ? "none" : `only the explained ${listed.map((a) => `"${a}"`).join(", ")}`}`
          : `the Alerts tab lists ${badge} alerts: ${text.split("Layouts\n")[1]?.replace(/\n/g, " | ").slice(0, 300)}`,
      };
    },
    async clear(page) {
      await page.evaluate(() => document.querySelector('[data-testid="sidebar-close-left"]')?.click());
      await dismissHint(page);
    },
    async setPoint(page, value) {
      if (!(await page.$('[data-testid="global-variable-value-input"]'))) await page.click('[data-testid="right-sidebar-button"]');
      await paste(page, '[data-testid="global-variable-value-input"]', value);
    },
  };
}

/** Dismisses the 3D panel's first-use hint, which covers part of the map. */
async function dismissHint(page) {
  await page.evaluate(() => {
    const hint = [...document.querySelectorAll("div")].find((d) => d.innerText === "Open settings to configure topics and layers.");
    let box = hint;
    while (box && !box.querySelector("button")) box = box.parentElement;
    box?.querySelector("button")?.click();
  });
}

/** Re-runs `f` until it says ok or the time is up; returns its last answer. */
async function poll(f, ms = timeoutMs) {
  const end = Date.now() + ms;
  for (;;) {
    const answer = await f();
    if (answer.ok || Date.now() > end) return answer;
    await sleep(1000);
  }
}

/** Clicks the button, tab or list button whose first line of text is `text`, once it appears. */
async function clickText(page, text) {
  await page.waitForFunction(
    (t) => {
      const label = (b) => b.innerText.split("\n")[0].trim();
      const el = [...document.querySelectorAll("button, [role=button], [role=tab]")].find((b) => label(b) === t);
      el?.click();
      return el !== undefined;
    },
    { timeout: 10000 },
    text,
  );
}

async function panelText(page, id) {
  return page.evaluate(
    (i) => (document.querySelector(`[data-testid="panel-mouseenter-container ${i}"]`)?.innerText ?? "").replace(/\s+/g, " "),
    id,
  );
}

/**
 * One screenshot of the whole page, and where each panel's largest canvas and the boxes
 * of its floating legend are: every check of a round reads the same instant.
 */
async function snapshot(page) {
  const layoutOf = await page.evaluate((ids) => {
    const out = {};
    for (const i of ids) {
      const panel = document.querySelector(`[data-testid="panel-mouseenter-container ${i}"]`);
      const canvases = [...(panel?.querySelectorAll("canvas") ?? [])].map((c) => c.getBoundingClientRect());
      const best = canvases.sort((a, b) => b.width * b.height - a.width * a.height)[0];
      if (!best || best.width === 0) continue;
      // The legend floats over the canvas; its rows are not the plot.
      const legend = [...panel.querySelectorAll('[class*="rootFloating"] *')]
        .map((e) => e.getBoundingClientRect())
        .filter((r) => r.width > 0 && r.height > 0 && r.height < 100)
        .map((r) => ({ x: r.x - best.x, y: r.y - best.y, width: r.width, height: r.height }));
      out[i] = { canvas: { x: best.x, y: best.y, width: best.width, height: best.height }, legend };
    }
    return out;
  }, Object.keys(layout.configById));
  const png = decodePng(await page.screenshot({ type: "png", captureBeyondViewport: false }));
  return { png, panels: layoutOf };
}

function canvasOf(snap, id) {
  const at = snap.panels[id];
  return at ? crop(snap.png, at.canvas) : undefined;
}

function seriesColours(hex) {
  const rgb = hexToRgb(hex);
  return [rgb, darkened(rgb)];
}

/** Pixels of each configured series in a plot's canvas, the legend left out. */
function plotSeries(snap, id) {
  const png = canvasOf(snap, id);
  const paths = layout.configById[id].paths.filter((p) => p.enabled);
  return {
    png,
    series: paths.map((p) => {
      // A series without a colour in the layout gets Foxglove's palette, which the check cannot know.
      const m = png && p.color ? punch(mask(png, seriesColours(p.color), TOLERANCE), png.width, snap.panels[id].legend) : new Uint8Array();
      return { label: p.label ?? p.value, colour: p.color, mask: m, pixels: count(m) };
    }),
  };
}

/** Where the separation and the threshold lie in the separation plot. */
function separation(snap) {
  const { png, series } = plotSeries(snap, "Plot!separation");
  const [s, t] = series;
  if (!png || s.pixels < MIN_PIXELS || t.pixels < MIN_PIXELS) {
    return { ok: false, crosses: undefined, detail: `separation ${s.pixels} px, threshold ${t.pixels} px` };
  }
  const rs = rows(s.mask, png.width);
  const rt = rows(t.mask, png.width);
  // Rows grow downwards: the separation reaches the threshold when its top is above the
  // line; "far below" is a quarter of the plot's height under it.
  const gap = (rs.top - rt.median) / png.height;
  return {
    ok: true,
    crosses: gap < 0.25,
    detail: `the separation tops out ${Math.abs(gap * 100).toFixed(0)}% of the plot height ${gap >= 0 ? "below" : "above"} the threshold line`,
  };
}

/**
 * What the layout of the record's kind shows, with the expected values read from the
 * record: `verdict(v)` gives the texts the message panel shows when the layout variable is
 * `v` and whether that point is chaotic; `other` is a regular point to switch to; `grid`
 * names the 3D panel and its grid topic.
 */
function kindSpec() {
  if (record.kind === "map") {
    return {
      message: "RawMessages!point",
      verdict: (id) => {
        const p = record.points.get(id);
        return { texts: [`point ${id}`, `class "${p.class}"`, `t_star ${p.t_star}`], chaotic: p.chaotic };
      },
      other: (REGULAR.j - 1) * record.config.grid.v_star.n + (REGULAR.i - 1),
      otherName: `(${REGULAR.i}, ${REGULAR.j})`,
      grid: { panel: "3D!map", topic: "/stickslip/map" },
    };
  }
  if (record.kind === "portrait") {
    const points = record.first.get("/stickslip/portraits").points;
    const regular = points.find((p) => p.class === "regular");
    return {
      message: "RawMessages!point",
      verdict: (k) => {
        const p = points.find((q) => q.point === k);
        return { texts: [`label "${p.label}"`, `class "${p.class}"`, `stick_fraction ${p.stick_fraction}`], chaotic: p.class === "chaotic" };
      },
      other: regular?.point,
      otherName: regular?.label,
    };
  }
  if (record.kind === "friction") {
    const f = record.first.get("/stickslip/friction");
    return { message: "RawMessages!jump", verdict: () => ({ texts: [String(f.jump_max)] }) };
  }
  if (record.kind === "orbit") {
    const head = record.first.get("/stickslip/orbit_melnikov");
    return { message: "RawMessages!threshold", verdict: () => ({ texts: [`parameter "${head.parameter}"`, `gamma_c ${head.gamma_c}`] }) };
  }
  if (record.kind === "basin") {
    const a = record.first.get("/stickslip/basin").attractors;
    return {
      message: "RawMessages!attractors",
      verdict: () => ({ texts: [`k ${a.k}`, `gamma ${a.gamma}`, `starts ${a.starts}`] }),
      grid: { panel: "3D!basin", topic: "/stickslip/basin" },
    };
  }
  throw new Error(`no viewer layout for the kind ${record.kind}`);
}

/**
 * A grid in the 3D panel: each value of its coloured field on its share of the drawn cells,
 * told apart by the turbo colour the layout gives it, within 3 percentage points of its
 * share of the record's cells.
 */
function gridCheck(png) {
  const { panel, topic } = spec.grid;
  const settings = layout.configById[panel].topics[topic];
  const name = `${panel} draws the grid, each ${settings.colorField} on its share of the cells`;
  if (!png) return { name, ok: false, detail: "no canvas" };
  const total = [...record.cells.values()].reduce((a, b) => a + b, 0);
  const drawn = [...record.cells.keys()].sort((a, b) => a - b).map((c) => {
    const t = (c - settings.minValue) / (settings.maxValue - settings.minValue);
    return { c, pixels: count(mask(png, [turbo(t)], MAP_TOLERANCE)), share: record.cells.get(c) / total };
  });
  const sum = drawn.reduce((a, d) => a + d.pixels, 0);
  const ok = sum >= 0.01 * png.width * png.height && drawn.every((d) => Math.abs(d.pixels / sum - d.share) <= 0.03);
  const detail = drawn
    .map((d) => `${settings.colorField} ${d.c}: ${((100 * d.pixels) / Math.max(sum, 1)).toFixed(1)}% drawn, ${(100 * d.share).toFixed(1)}% of the cells`)
    .join("; ");
  return { name, ok, detail };
}

async function checkPanels(page, id) {
  const snap = await snapshot(page);
  const out = [];
  for (const [panel, config] of Object.entries(layout.configById)) {
    if (!panel.startsWith("Plot!")) continue;
    const { png, series } = plotSeries(snap, panel);
    const drawn = series.every((s) => s.pixels >= MIN_PIXELS);
    out.push({
      name: `${panel} draws every series`,
      ok: drawn,
      detail: series.map((s) => `${s.label}: ${s.pixels} px of ${s.colour}`).join("; "),
    });
    if (config.paths.every((p) => p.showLine === false)) {
      // A scatter (samples of a set, not of a curve in time): at least 10 separate marks,
      // 80% of them dots, at most 12 px or 1% of the plot across (where marks crowd, as in
      // an orbit diagram's chaotic bands, they touch; joined by lines they would be strokes).
      const comps = series.flatMap((s) => (s.mask ? components(s.mask, png.width) : []));
      const dot = Math.max(12, 0.01 * Math.max(png.width, png.height));
      const dots = comps.filter((c) => Math.max(c.width, c.height) <= dot).length;
      out.push({
        name: `${panel} is a scatter`,
        ok: drawn && comps.length >= 10 && dots >= 0.8 * comps.length,
        detail: `${comps.length} separate marks, ${((100 * dots) / Math.max(comps.length, 1)).toFixed(1)}% of them dots`,
      });
    }
  }
  // Each plot and the 3D panel show the title the layout gives them.
  for (const [panel, config] of Object.entries(layout.configById)) {
    const title = config.foxglovePanelTitle;
    if (!title || panel.startsWith("RawMessages!")) continue;
    const shown = (await panelText(page, panel)).includes(title.replace(/\s+/g, " "));
    out.push({ name: `${panel} shows its title`, ok: shown, detail: shown ? title : `no "${title}" in the panel` });
  }
  const expect = spec.verdict(id);
  if (layout.configById["Plot!separation"]) {
    const sep = separation(snap);
    out.push({
      name: `Plot!separation at point ${id}: ${expect.chaotic ? "chaotic" : "regular"}`,
      ok: sep.ok && sep.crosses === expect.chaotic,
      detail: sep.detail,
    });
  }
  const text = await panelText(page, spec.message);
  const missing = expect.texts.filter((w) => !text.includes(w));
  out.push({
    name: `${spec.message} shows what the record holds`,
    ok: missing.length === 0,
    detail: missing.length === 0 ? expect.texts.join(", ") : `missing ${missing.join(", ")}`,
  });
  if (spec.grid) out.push(gridCheck(canvasOf(snap, spec.grid.panel)));
  return out;
}
