// The dashboard against a live exo run: opens the page exo-monitor --live serves, watches it for
// <seconds> and checks that it connected, that the values shown change, that every plot drew its
// series, that the process table lists every role with its real-time settings and that the
// monitor's counters advance. Saves a screenshot. Exit 0: all held; 1: a check failed (the
// reason on stderr); 2: bad arguments.
// Usage: node dashboard_check.mjs <url, e.g. http://127.0.0.1:8765/> <screenshot.png> <seconds>
import { mkdirSync } from "node:fs";
import { dirname, resolve } from "node:path";
import { pathToFileURL } from "node:url";
import {
  CheckFailure, check, checkAllRoles, checkPlotsDrawn, checkWindow, openDashboard, sleep, snapshot, summary, waitFor,
} from "./checks.mjs";

// The monitor publishes its periodic channels (status, loop_histogram, monitor) about once a second.
const PERIODIC_WAIT_MS = 5000;

// The readouts show the newest message of their channel (when the two are of one sample).
function checkReadoutsConsistent(seen) {
  for (const [field, channel] of [["e1_rad", "tracking"], ["e3_rad", "tracking"], ["u1_Nm", "torques"], ["u2_Nm", "torques"]]) {
    const readout = seen.readouts[field];
    const message = seen.latest[channel];
    if (!message || String(message.k) !== readout.k) continue;
    const shown = readout.value === "null" ? null : Number(readout.value);
    check(shown === (message[field] ?? null), `readout ${field} shows ${readout.value}, the newest ${channel} has ${message[field]}`);
  }
}

export async function checkLiveDashboard(url, screenshotPath, seconds) {
  const { page, problems, close } = await openDashboard(url);
  try {
    const first = await waitFor(page, "the page to connect and receive tracking",
      (seen) => seen.connection === "connected" && seen.messageCounts.tracking > 0, 15000);
    const snapshots = [first];
    const end = Date.now() + seconds * 1000;
    while (Date.now() < end) {
      await sleep(1000);
      snapshots.push(await snapshot(page));
    }
    // Every role's status, and a histogram, arrive within a few periods of the monitor.
    const last = await waitFor(page, "every role in the process table and a loop histogram",
      (seen) => ["plant", "observer", "controller", "monitor"].every((role) => seen.processes.some((row) => row.role === role)) &&
        seen.messageCounts.loop_histogram > 0 && seen.messageCounts.monitor > 1, PERIODIC_WAIT_MS);
    snapshots.push(last);

    check(last.latest.tracking.k > first.latest.tracking.k,
      `tracking k did not advance in ${seconds} s: ${first.latest.tracking.k} then ${last.latest.tracking.k}`);
    const e1Texts = new Set(snapshots.map((seen) => seen.readouts.e1_rad.text));
    check(e1Texts.size > 1, `the e1 readout showed only "${[...e1Texts][0]}" for ${seconds} s`);
    const clocks = new Set(snapshots.map((seen) => seen.clockText));
    check(clocks.size > 1, `the run clock stayed at "${first.clockText}"`);
    const withRows = snapshots.filter((seen) => seen.monitor.rows !== "–").map((seen) => Number(seen.monitor.rows));
    check(withRows.length > 1 && withRows[withRows.length - 1] > withRows[0], `the monitor's rows did not advance: ${withRows.join(", ")}`);
    for (const seen of snapshots) {
      checkReadoutsConsistent(seen);
      checkWindow(seen);
    }
    checkAllRoles(last);
    checkPlotsDrawn(last);
    check(problems.length === 0, `the page reported problems:\n  ${problems.join("\n  ")}`);

    mkdirSync(dirname(resolve(screenshotPath)), { recursive: true });
    await page.screenshot({ path: screenshotPath, fullPage: true });
    return {
      url, screenshot: resolve(screenshotPath), ...summary(last),
      trackingK: [first.latest.tracking.k, last.latest.tracking.k],
      processes: last.processes.map((row) => ({ role: row.role, state: row.state, realtime_settings: row.realtime_settings })),
      monitor: last.monitor, histogram: last.histogramText,
      seriesPixels: Object.fromEntries(Object.entries(last.pixels).map(([id, p]) => [id, p.series])),
    };
  } finally {
    await close();
  }
}

if (import.meta.url === pathToFileURL(process.argv[1]).href) {
  const [url, screenshotPath, secondsText] = process.argv.slice(2);
  const seconds = Number(secondsText);
  if (!url || !screenshotPath || !(seconds > 0)) {
    console.error("usage: node dashboard_check.mjs <url> <screenshot.png> <seconds (> 0)>");
    process.exit(2);
  }
  checkLiveDashboard(url, screenshotPath, seconds).then((result) => {
    console.log(`dashboard check: OK ${JSON.stringify(result)}`);
    console.log(`screenshot: ${result.screenshot}`);
    process.exit(0);
  }, (error) => {
    console.error(error instanceof CheckFailure ? `dashboard check: FAIL: ${error.message}` : error);
    process.exit(1);
  });
}
