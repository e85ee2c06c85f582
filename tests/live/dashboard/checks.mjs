// What the dashboard's browser tests share: headless Debian chromium through playwright-core, a
// snapshot of what the page shows, and counts of each plot's series pixels.
import { mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { chromium } from "playwright-core";

export const CHROMIUM = "/usr/bin/chromium";
export const VIEWPORT = { width: 1400, height: 900 };
// A series drawn across even a second of a plot's window leaves hundreds of pixels of its colour
// in the canvas; one that drew nothing leaves none (axes, grid and labels use other colours, the
// legend is not in the canvas).
export const MIN_SERIES_PIXELS = 50;
export const ROLES = ["plant", "observer", "controller", "monitor"];

export class CheckFailure extends Error {}

export function check(condition, what) {
  if (!condition) throw new CheckFailure(what);
}

export const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

// A fresh profile each run; the flags keep chromium off the network (closed here: it would try
// Google's hosts at every start) and out of the sandbox, which needs privileges a test lacks.
export async function openDashboard(url) {
  const profile = mkdtempSync(join(tmpdir(), "exo-dashboard-chromium-"));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    viewport: VIEWPORT,
    args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync"],
  });
  const page = context.pages()[0] || (await context.newPage());
  const problems = [];
  const origin = new URL(url).origin;
  page.on("pageerror", (error) => problems.push(`page error: ${error.message}`));
  page.on("console", (message) => {
    // Chromium logs each refused reconnection attempt; the page shows that state itself.
    if (message.type() === "error" && !/^WebSocket connection to .* failed/.test(message.text())) {
      problems.push(`console error: ${message.text()}`);
    }
  });
  // Every asset comes from the monitor itself: the page must work with no internet.
  page.on("request", (request) => {
    const requested = new URL(request.url());
    const sameServer = requested.origin === origin || (requested.protocol === "ws:" && requested.host === new URL(url).host);
    if (!sameServer && requested.protocol !== "data:") problems.push(`request to another server: ${request.url()}`);
  });
  page.on("requestfailed", (request) => {
    if (!request.url().startsWith("ws:")) problems.push(`request failed: ${request.url()} (${request.failure()?.errorText})`);
  });
  const response = await page.goto(url, { waitUntil: "load" });
  check(response && response.ok(), `GET ${url} answered ${response ? response.status() : "nothing"}`);
  const close = async () => {
    await context.close();
    rmSync(profile, { recursive: true, force: true });
  };
  return { page, problems, close };
}

// Polls the page until predicate(snapshot) holds; throws what it last saw after timeoutMs.
export async function waitFor(page, what, predicate, timeoutMs) {
  const deadline = Date.now() + timeoutMs;
  let seen = null;
  while (Date.now() < deadline) {
    seen = await snapshot(page);
    if (predicate(seen)) return seen;
    await sleep(200);
  }
  throw new CheckFailure(`timed out after ${timeoutMs} ms waiting for ${what}; the page showed ${JSON.stringify(summary(seen))}`);
}

export function summary(seen) {
  if (!seen) return null;
  return { connection: seen.connection, connectionText: seen.connectionText, counts: seen.messageCounts,
    roles: seen.processes.map((row) => `${row.role}:${row.state}`) };
}

// What the page shows, read from the DOM, plus window.exoDashboard (the page's own state) and the
// number of pixels of each series' colour in each plot's canvas.
export async function snapshot(page) {
  return page.evaluate(() => {
    const dashboard = window.exoDashboard;
    const readouts = {};
    for (const element of document.querySelectorAll("#readouts dd")) {
      readouts[element.id.replace(/^readout-/, "")] = {
        text: element.textContent, value: element.dataset.value ?? null, k: element.dataset.k ?? null,
      };
    }
    const processes = [...document.querySelectorAll("#processes tbody tr[data-role]")].map((row) => {
      const cells = {};
      for (const cell of row.querySelectorAll("td")) cells[cell.dataset.field] = cell.textContent;
      return { role: row.dataset.role, ...cells };
    });
    const monitor = {};
    for (const element of document.querySelectorAll("#monitor-counters dd")) {
      monitor[element.id.replace(/^monitor-/, "")] = element.textContent;
    }
    const hex = (color) => [1, 3, 5].map((i) => parseInt(color.slice(i, i + 2), 16));
    const pixels = {};
    for (const [id, plot] of Object.entries(dashboard.plots)) {
      const canvas = document.querySelector(`#plot-${id} canvas`);
      const image = canvas.getContext("2d").getImageData(0, 0, canvas.width, canvas.height).data;
      const targets = plot.strokes.map(hex);
      const counts = targets.map(() => 0);
      let drawn = 0;
      for (let i = 0; i < image.length; i += 4) {
        if (image[i + 3] === 0) continue;
        ++drawn;
        if (image[i + 3] < 150) continue;
        targets.forEach(([r, g, b], s) => {
          if (Math.abs(image[i] - r) + Math.abs(image[i + 1] - g) + Math.abs(image[i + 2] - b) <= 48) ++counts[s];
        });
      }
      pixels[id] = { series: counts, drawn, width: canvas.width, height: canvas.height };
    }
    const plotData = {};
    for (const [id, plot] of Object.entries(dashboard.plots)) plotData[id] = plot.data();
    return {
      connection: document.getElementById("connection").dataset.state,
      connectionText: document.getElementById("connection").textContent,
      clockText: document.getElementById("run-clock").textContent,
      histogramText: document.getElementById("histogram-figures").textContent,
      serverName: dashboard.serverName,
      connects: dashboard.connects,
      subscribedTopics: [...dashboard.subscribedTopics],
      messageCounts: { ...dashboard.messageCounts },
      latest: JSON.parse(JSON.stringify(dashboard.latest)),
      windowSeconds: dashboard.windowSeconds,
      clockS: dashboard.runClockS(),
      readouts, processes, monitor, pixels, plotData,
    };
  });
}

// Every plot has drawn each of its series (the histogram once one arrived).
export function checkPlotsDrawn(seen) {
  for (const [id, counts] of Object.entries(seen.pixels)) {
    counts.series.forEach((count, s) => {
      check(count >= MIN_SERIES_PIXELS, `plot ${id}: series ${s} has ${count} pixels of its colour ` +
        `(at least ${MIN_SERIES_PIXELS} expected; ${counts.drawn} of ${counts.width}x${counts.height} drawn)`);
    });
  }
}

// The rolling plots hold the last windowSeconds of the run's time, in order; once the run is
// longer than that, the oldest point is within fillGapS of the window's edge (the channels arrive
// at up to 60 Hz: a real run's gaps may be longer).
export function checkWindow(seen, fillGapS) {
  const clock = seen.clockS;
  for (const [id, columns] of Object.entries(seen.plotData)) {
    if (id === "histogram" || columns[0].length === 0) continue;
    const t = columns[0];
    check(t[0] >= clock - seen.windowSeconds && t[t.length - 1] <= clock,
      `plot ${id} holds t ${t[0]} to ${t[t.length - 1]} s, outside the window ending at the run clock ${clock} s`);
    for (let i = 1; i < t.length; ++i) check(t[i] >= t[i - 1], `plot ${id}: t goes back at point ${i}`);
    if (fillGapS !== undefined && clock > seen.windowSeconds + 1) {
      check(t[0] <= clock - seen.windowSeconds + fillGapS,
        `plot ${id} starts at t ${t[0]} s, over ${fillGapS} s after its window's edge ${clock - seen.windowSeconds} s`);
    }
  }
}

export function checkAllRoles(seen) {
  const roles = seen.processes.map((row) => row.role);
  for (const role of ROLES) check(roles.includes(role), `the process table lacks ${role}: it lists ${roles.join(", ")}`);
  for (const row of seen.processes) {
    check(row.realtime_settings && row.realtime_settings !== "–", `${row.role}: no real-time settings shown`);
    check(["STARTING", "RUNNING", "FINISHED", "FAILED"].includes(row.state), `${row.role}: state "${row.state}"`);
  }
}
