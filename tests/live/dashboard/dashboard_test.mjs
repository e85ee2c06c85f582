// CTest live.dashboard_fixture: the dashboard in headless Debian chromium against
// exo-dashboard-fixture, which serves the staged page and publishes the pattern of pattern.mjs.
// Checks that the page shows what was published (and that it changes), that every plot drew its
// series, the process table, the monitor's counters, a warning when the data stops, an error
// state when the server goes away and a reconnection when it is back; then runs the real-run check (dashboard_check.mjs) on it.
// Saves screenshots into <output folder>.
// Usage: node dashboard_test.mjs <exo-dashboard-fixture> <staged dashboard folder> <output folder>
import { spawn } from "node:child_process";
import { mkdirSync } from "node:fs";
import { join } from "node:path";
import { createInterface } from "node:readline";
import {
  CheckFailure, check, checkAllRoles, checkPlotsDrawn, checkWindow, openDashboard, sleep, snapshot, waitFor,
} from "./checks.mjs";
import { checkLiveDashboard } from "./dashboard_check.mjs";
import { expected, expectedHistogram, realtimeSettings, roles } from "./pattern.mjs";

// Trigonometry in V8 and in the C library may differ in the last bit; everything else is exact.
const TRIG_TOLERANCE = 1e-12;

const [fixturePath, staticRoot, outputDir] = process.argv.slice(2);
if (!fixturePath || !staticRoot || !outputDir) {
  console.error("usage: node dashboard_test.mjs <exo-dashboard-fixture> <staged dashboard folder> <output folder>");
  process.exit(2);
}
mkdirSync(outputDir, { recursive: true });

function startFixture(port) {
  const child = spawn(fixturePath, [staticRoot, String(port), "120"], { stdio: ["pipe", "pipe", "inherit"] });
  const exited = new Promise((resolve) => child.on("exit", (code, signal) => resolve({ code, signal })));
  const portLine = new Promise((resolve, reject) => {
    const lines = createInterface({ input: child.stdout });
    lines.on("line", (line) => {
      const match = /^port (\d+)$/.exec(line);
      if (match) resolve(Number(match[1]));
    });
    exited.then(({ code, signal }) => reject(new Error(`exo-dashboard-fixture exited (code ${code}, signal ${signal}) before its port line`)));
  });
  return { child, exited, portLine };
}

async function stopFixture(fixture) {
  fixture.child.stdin.end();  // the fixture ends when its stdin closes
  const { code, signal } = await fixture.exited;
  check(code === 0, `exo-dashboard-fixture exited with code ${code}, signal ${signal} (non-zero: publish() refused samples)`);
}

function close(actual, wanted, tolerance, what) {
  if (wanted === null) {
    check(actual === null, `${what}: ${actual}, expected null (no command)`);
  } else {
    check(typeof actual === "number" && Math.abs(actual - wanted) <= tolerance, `${what}: ${actual}, expected ${wanted}`);
  }
}

// The newest message of each per-sample channel equals what the fixture published for its k.
function checkLatestAgainstPattern(seen) {
  for (const channel of ["tracking", "disturbances", "torques", "latency"]) {
    const message = seen.latest[channel];
    check(message && Number.isInteger(message.k), `no ${channel} message with a k`);
    const wanted = expected(message.k)[channel];
    for (const [field, value] of Object.entries(wanted)) {
      const tolerance = field === "k" || field === "t_s" || field.startsWith("loop") || field.startsWith("deadline") ? 0 : TRIG_TOLERANCE;
      close(message[field], value, tolerance, `/exo/${channel}/json k=${message.k} ${field}`);
    }
  }
}

// The text readouts show the page's newest values, formatted, and those are the fixture's.
function checkReadouts(seen) {
  const readouts = [["e1_rad", "tracking", 5, "rad"], ["e3_rad", "tracking", 5, "rad"],
    ["u1_Nm", "torques", 3, "N·m"], ["u2_Nm", "torques", 3, "N·m"]];
  for (const [field, channel, digits, unit] of readouts) {
    const readout = seen.readouts[field];
    const k = Number(readout.k);
    check(Number.isInteger(k), `readout ${field} has no k`);
    const wanted = expected(k)[channel][field];
    if (wanted === null) {
      check(readout.value === "null" && readout.text === "– (no command)", `readout ${field} at k=${k}: "${readout.text}", expected no command`);
    } else {
      close(Number(readout.value), wanted, TRIG_TOLERANCE, `readout ${field} at k=${k}`);
      const text = `${Number(readout.value).toFixed(digits)} ${unit}`;
      check(readout.text === text, `readout ${field} shows "${readout.text}", expected "${text}"`);
    }
  }
}

function checkHistogram(seen) {
  const message = seen.latest.loop_histogram;
  check(message, "no loop_histogram message");
  const k = Math.round(message.t_s * 1000);
  const wanted = expectedHistogram(k);
  for (const field of ["samples", "p50_us", "p99_us", "max_us", "bin_upper_us", "counts"]) {
    check(JSON.stringify(message[field]) === JSON.stringify(wanted[field]),
      `loop_histogram at k=${k} ${field}: ${JSON.stringify(message[field])}, expected ${JSON.stringify(wanted[field])}`);
  }
  const text = `${wanted.samples} records · p50 ${wanted.p50_us.toFixed(1)} µs · p99 ${wanted.p99_us.toFixed(1)} µs · max ${wanted.max_us.toFixed(1)} µs`;
  check(seen.histogramText === text, `histogram figures "${seen.histogramText}", expected "${text}"`);
  const [bins, counts] = seen.plotData.histogram;
  check(JSON.stringify(bins) === JSON.stringify(message.bin_upper_us) && JSON.stringify(counts) === JSON.stringify(message.counts),
    "the histogram plot does not hold the newest loop_histogram");
}

// Samples without a command are gaps (null) in the torque plot, the others values.
function checkGaps(seen) {
  const [t, u1, u2] = seen.plotData.torques;
  let gaps = 0;
  t.forEach((tS, i) => {
    const wanted = expected(Math.round(tS * 1000)).torques;
    check((u1[i] === null) === (wanted.u1_Nm === null) && (u2[i] === null) === (wanted.u2_Nm === null),
      `torque plot at t=${tS}: u1 ${u1[i]}, u2 ${u2[i]}; expected ${wanted.u1_Nm === null ? "a gap" : "values"}`);
    if (u1[i] === null) ++gaps;
  });
  check(gaps > 0, `no gap in the torque plot's ${t.length} points (t ${t[0]} to ${t[t.length - 1]} s holds a block without command)`);
}

async function main() {
  let fixture = startFixture(0);
  const port = await fixture.portLine;
  const url = `http://127.0.0.1:${port}/`;
  console.log(`exo-dashboard-fixture on ${url}`);
  const { page, problems, close: closeBrowser } = await openDashboard(url);
  try {
    // Roles switch to RUNNING after the first second; 2.3 s in, the torques have had a gap (at 1.8 s).
    const first = await waitFor(page, "all roles RUNNING and a torque gap behind",
      (seen) => seen.connection === "connected" && seen.processes.length === roles.length &&
        seen.processes.every((row) => row.state === "RUNNING") && seen.latest.tracking?.k >= 2300 &&
        seen.latest.loop_histogram?.samples > 0, 15000);
    // Past the 10 s window, so that the plots have rolled.
    const second = await waitFor(page, "11.5 s of the run", (seen) => seen.latest.tracking?.k >= 11500, 15000);

    check(second.serverName === "exo-dashboard-fixture", `server name ${second.serverName}`);
    const jsonTopics = ["disturbances", "estimates", "latency", "loop_histogram", "monitor", "status", "surfaces", "torques", "tracking"]
      .map((name) => `/exo/${name}/json`);
    check(JSON.stringify([...second.subscribedTopics].sort()) === JSON.stringify(jsonTopics),
      `subscribed to ${second.subscribedTopics.join(", ")}; expected the JSON channels only`);
    for (const seen of [first, second]) {
      checkLatestAgainstPattern(seen);
      checkReadouts(seen);
      checkHistogram(seen);
      // Points come every 1/60 s; 0.5 s allows for the server's io thread starved on a loaded machine.
      checkWindow(seen, 0.5);
    }
    checkGaps(second);
    check(second.latest.tracking.k > first.latest.tracking.k, `tracking k did not advance: ${first.latest.tracking.k} then ${second.latest.tracking.k}`);
    check(second.readouts.e1_rad.text !== first.readouts.e1_rad.text,
      `the e1 readout did not change from k=${first.latest.tracking.k} to ${second.latest.tracking.k}: "${first.readouts.e1_rad.text}"`);
    check(second.clockText !== first.clockText, `the run clock did not change: "${first.clockText}"`);

    checkAllRoles(second);
    check(JSON.stringify(second.processes.map((row) => row.role)) === JSON.stringify(roles),
      `process table order ${second.processes.map((row) => row.role).join(", ")}`);
    for (const row of second.processes) {
      check(row.realtime_settings === realtimeSettings[row.role], `${row.role} settings "${row.realtime_settings}"`);
      check(Number(row.samples_processed) > 1000, `${row.role} samples ${row.samples_processed}`);
    }
    const plant = second.processes.find((row) => row.role === "plant");
    check(plant.deadline_misses === String(Math.floor((Number(plant.samples_processed) - 1) / 1500)),
      `plant deadline misses ${plant.deadline_misses} at ${plant.samples_processed} samples`);

    const rows = Number(second.monitor.rows);
    check(Number.isInteger(rows) && rows > 1000 && (rows - 1) % 1000 === 0, `monitor rows "${second.monitor.rows}"`);
    check(second.monitor.expected_samples === second.monitor.rows, `expected samples ${second.monitor.expected_samples}`);
    check(second.monitor.live_clients === "1", `live clients "${second.monitor.live_clients}", expected 1 (this page)`);
    check(Number(second.monitor.live_messages_sent) > 0, `live messages sent "${second.monitor.live_messages_sent}"`);
    check(Number(second.monitor.live_dropped_decimated) > 0, "no decimated samples counted at 1 kHz into 60 Hz");

    checkPlotsDrawn(second);
    const screenshot = join(outputDir, "dashboard_fixture.png");
    await page.screenshot({ path: screenshot, fullPage: true });
    console.log(`screenshot: ${screenshot}`);
    console.log(`seen: tracking k ${first.latest.tracking.k} -> ${second.latest.tracking.k}, e1 "${first.readouts.e1_rad.text}" -> ` +
      `"${second.readouts.e1_rad.text}", messages ${JSON.stringify(second.messageCounts)}, series pixels ` +
      JSON.stringify(Object.fromEntries(Object.entries(second.pixels).map(([id, p]) => [id, p.series]))));

    // The server stays but sends nothing (a stalled monitor): the page says so, and recovers.
    fixture.child.stdin.write("pause\n");
    const silent = await waitFor(page, "the page to say it has no data",
      (seen) => seen.connection === "stale" && /no data for \d+ s/.test(seen.connectionText), 8000);
    console.log(`paused: "${silent.connectionText}"`);
    fixture.child.stdin.write("resume\n");
    const resumed = await waitFor(page, "the page to show data again",
      (seen) => seen.connection === "connected" && seen.latest.tracking.k > silent.latest.tracking.k + 3000, 8000);
    checkLatestAgainstPattern(resumed);
    // The pause is a break in the lines (the pattern's e1 is never null): no two points over 0.5 s apart are joined.
    const [pausedT, pausedE1] = resumed.plotData.tracking;
    check(pausedE1.some((value) => value === null), "no break in the tracking plot across the pause");
    for (let i = 1; i < pausedT.length; ++i) {
      check(pausedT[i] - pausedT[i - 1] <= 0.5 || pausedE1[i] === null || pausedE1[i - 1] === null,
        `the tracking plot joins t ${pausedT[i - 1]} and ${pausedT[i]} s across the pause`);
    }

    // The server goes away: the page says so.
    const lastK = resumed.latest.tracking.k;
    await stopFixture(fixture);
    const gone = await waitFor(page, "the page to say disconnected",
      (seen) => seen.connection === "disconnected" && /disconnected/.test(seen.connectionText), 5000);
    const goneScreenshot = join(outputDir, "dashboard_disconnected.png");
    await page.screenshot({ path: goneScreenshot });
    console.log(`disconnected: "${gone.connectionText}"; screenshot: ${goneScreenshot}`);

    // A new run on the same port: the page reconnects by itself and starts its plots afresh.
    fixture = startFixture(port);
    await fixture.portLine;
    const back = await waitFor(page, "the page to reconnect and show the new run",
      (seen) => seen.connection === "connected" && seen.connects === 2 && seen.latest.tracking?.k < lastK &&
        seen.messageCounts.tracking > 0 && seen.plotData.tracking[0].length > 0, 15000);
    check(back.plotData.tracking[0][0] < 5, `after the reconnection the tracking plot starts at t=${back.plotData.tracking[0][0]} s, not with the new run`);
    checkLatestAgainstPattern(back);
    console.log(`reconnected: "${back.connectionText}", tracking k ${back.latest.tracking.k}`);

    // The real-run check (dashboard_check.mjs, for exo-monitor --live) holds on the fixture, in a browser of its own.
    const result = await checkLiveDashboard(url, join(outputDir, "dashboard_check.png"), 3);
    console.log(`dashboard_check.mjs on the fixture: tracking k ${result.trackingK.join(" -> ")}, ` +
      `roles ${result.processes.map((row) => `${row.role}:${row.state}`).join(" ")}; screenshot: ${result.screenshot}`);
    await stopFixture(fixture);

    check(problems.length === 0, `the page reported problems:\n  ${problems.join("\n  ")}`);
    console.log("dashboard fixture test: OK");
  } finally {
    await closeBrowser();
    if (fixture.child.exitCode === null) fixture.child.kill();
  }
}

main().then(() => process.exit(0), (error) => {
  console.error(error instanceof CheckFailure ? `FAIL: ${error.message}` : error);
  process.exit(1);
});
