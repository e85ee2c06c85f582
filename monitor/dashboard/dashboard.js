// exo live dashboard: subscribes to the monitor's /exo/<name>/json channels over the Foxglove
// WebSocket protocol (v1) on the port that served this page and draws the last WINDOW_S seconds
// of the run's time with uPlot (a global from uPlot.iife.min.js). The channels and their fields
// are those of docs/dashboard.md; a null field (a sample without its command) is a gap.
"use strict";

(() => {
  const WINDOW_S = 10;
  const SUBPROTOCOL = "foxglove.websocket.v1";
  const JSON_TOPIC = /^\/exo\/([A-Za-z0-9_]+)\/json$/;
  const OP_MESSAGE_DATA = 0x01;
  const MESSAGE_DATA_HEADER_BYTES = 1 + 4 + 8;  // op, subscription id (u32 LE), timestamp (u64 LE, ns)
  const STALE_AFTER_MS = 3000;
  const PLOT_HEIGHT = 190;
  const BREAK_AFTER_S = 0.5;
  const RECONNECT_DELAYS_MS = [1000, 2000, 5000];
  const ROLE_ORDER = ["plant", "observer", "controller", "monitor"];

  const colors = { blue: "#0b6fb8", orange: "#e0600b", green: "#17884a", purple: "#7b3fb5" };

  // Rolling plots of the per-sample channels: x is t_s, one column per field.
  const plotSpecs = [
    { id: "tracking", channel: "tracking", yLabel: "error (rad)", digits: 5, series: [
      { field: "e1_rad", label: "e1 hip", stroke: colors.blue },
      { field: "e3_rad", label: "e3 knee", stroke: colors.orange }] },
    { id: "torques", channel: "torques", yLabel: "torque (N·m)", digits: 3, series: [
      { field: "u1_Nm", label: "u1 hip", stroke: colors.blue },
      { field: "u2_Nm", label: "u2 knee", stroke: colors.orange }] },
    { id: "d1", channel: "disturbances", yLabel: "torque (N·m)", digits: 3, series: [
      { field: "d1_Nm", label: "d1 true", stroke: colors.green },
      { field: "d1_hat_Nm", label: "d1 estimated", stroke: colors.purple, dash: [6, 4] }] },
    { id: "d2", channel: "disturbances", yLabel: "torque (N·m)", digits: 3, series: [
      { field: "d2_Nm", label: "d2 true", stroke: colors.green },
      { field: "d2_hat_Nm", label: "d2 estimated", stroke: colors.purple, dash: [6, 4] }] },
    { id: "deadline", channel: "latency", yLabel: "misses (count)", digits: 0, stepped: true, countRange: true, series: [
      { field: "deadline_misses", label: "deadline misses", stroke: colors.orange }] },
  ];

  const dashboard = {
    connection: "connecting",
    connectionText: "",
    serverName: null,
    sessionId: null,
    connects: 0,
    subscribedTopics: [],
    latest: {},            // channel name -> newest message (parsed JSON)
    messageCounts: {},     // channel name -> messages received since the page loaded
    serverStatus: null,    // newest status op from the server
    windowSeconds: WINDOW_S,
    plots: {},             // plot id -> { strokes, channel, fields, data() } for tests and debugging
    runClockS: () => runClockS,
  };
  window.exoDashboard = dashboard;

  const $ = (id) => document.getElementById(id);
  let runClockS = null;    // newest t_s of any per-sample channel
  let newestK = null;
  let lastDataMs = 0;

  // ---- rolling buffers ----------------------------------------------------------------------

  class RollingSeries {
    constructor(fields) {
      this.fields = fields;
      this.t = [];
      this.columns = fields.map(() => []);
    }
    push(message) {
      // Samples further apart than BREAK_AFTER_S (data paused, records lost) are not joined.
      const last = this.t.length > 0 ? this.t[this.t.length - 1] : null;
      if (last !== null && message.t_s - last > BREAK_AFTER_S) {
        this.t.push((last + message.t_s) / 2);
        for (const column of this.columns) column.push(null);
      }
      this.t.push(message.t_s);
      this.fields.forEach((field, i) => {
        const value = message[field];
        this.columns[i].push(typeof value === "number" ? value : null);
      });
    }
    // Drops the points before tMin; whether it dropped any.
    trimBefore(tMin) {
      let drop = 0;
      while (drop < this.t.length && this.t[drop] < tMin) ++drop;
      if (drop === 0) return false;
      this.t.splice(0, drop);
      for (const column of this.columns) column.splice(0, drop);
      return true;
    }
    clear() {
      this.t.length = 0;
      for (const column of this.columns) column.length = 0;
    }
    data() { return [this.t, ...this.columns]; }
  }

  // ---- plots --------------------------------------------------------------------------------

  // The last WINDOW_S seconds of the run's time; the first WINDOW_S seconds from 0.
  function windowRange() {
    if (runClockS === null || runClockS < WINDOW_S) return [0, WINDOW_S];
    return [runClockS - WINDOW_S, runClockS];
  }

  function plotWidth(element) {
    return Math.max(280, Math.floor(element.getBoundingClientRect().width));
  }

  function axisStyle(label, size) {
    return { label, size, space: 24, stroke: "#1d2330", grid: { stroke: "#e6e9ef", width: 1 }, ticks: { stroke: "#c9ced8" } };
  }

  function formatNumber(value, digits) {
    return value === null || value === undefined || Number.isNaN(value) ? "–" : Number(value).toFixed(digits);
  }

  const rollingPlots = plotSpecs.map((spec) => {
    const element = $("plot-" + spec.id);
    const buffer = new RollingSeries(spec.series.map((s) => s.field));
    const options = {
      width: plotWidth(element),
      height: PLOT_HEIGHT,
      scales: {
        x: { time: false, range: () => windowRange() },
        // A count from 0, its line clear of the bottom edge even while it stays at 0.
        ...(spec.countRange ? { y: { range: (u, min, max) => { const top = Math.max(4, Math.ceil((max || 0) * 1.1)); return [-0.05 * top, top]; } } } : {}),
      },
      axes: [axisStyle("t (s)", 40), axisStyle(spec.yLabel, 64)],
      cursor: { drag: { x: false, y: false } },
      legend: { live: false },
      series: [
        { label: "t (s)", value: (u, v) => formatNumber(v, 3) },
        ...spec.series.map((s) => ({
          label: s.label,
          stroke: s.stroke,
          width: 2,
          dash: s.dash,
          spanGaps: false,
          paths: spec.stepped ? uPlot.paths.stepped({ align: 1 }) : undefined,
          value: (u, v) => formatNumber(v, spec.digits),
        })),
      ],
    };
    const chart = new uPlot(options, buffer.data(), element);
    dashboard.plots[spec.id] = {
      strokes: spec.series.map((s) => s.stroke),
      channel: spec.channel,
      fields: spec.series.map((s) => s.field),
      data: () => buffer.data().map((column) => column.slice()),
    };
    return { spec, element, buffer, chart, dirty: false };
  });

  const histogramElement = $("plot-histogram");
  const histogramChart = new uPlot({
    width: plotWidth(histogramElement),
    height: PLOT_HEIGHT,
    // A log axis: the bins crowd below a few hundred µs and the tail reaches milliseconds.
    scales: { x: { time: false, distr: 3, log: 10 }, y: { range: (u, min, max) => [0, Math.max(1, max) * 1.05] } },
    axes: [{ ...axisStyle("round trip, bin upper edge (µs, log scale)", 40), space: 60 },
           axisStyle("records (count)", 64)],
    cursor: { drag: { x: false, y: false } },
    legend: { live: false },
    series: [
      { label: "bin (µs)", value: (u, v) => formatNumber(v, 0) },
      { label: "records", stroke: colors.blue, fill: colors.blue + "b3", width: 1,
        paths: uPlot.paths.bars({ size: [0.9, 40] }), points: { show: false },
        value: (u, v) => formatNumber(v, 0) },
    ],
  }, [[], []], histogramElement);
  dashboard.plots.histogram = {
    strokes: [colors.blue],
    channel: "loop_histogram",
    fields: ["counts"],
    data: () => histogramData.map((column) => column.slice()),
  };
  let histogramDirty = false;
  let histogramData = [[], []];

  new ResizeObserver(() => {
    for (const plot of rollingPlots) plot.chart.setSize({ width: plotWidth(plot.element), height: PLOT_HEIGHT });
    histogramChart.setSize({ width: plotWidth(histogramElement), height: PLOT_HEIGHT });
  }).observe(document.querySelector("main"));

  function clearPlots() {
    runClockS = null;
    newestK = null;
    for (const plot of rollingPlots) {
      plot.buffer.clear();
      plot.dirty = true;
    }
    histogramData = [[], []];
    histogramDirty = true;
  }

  // Redraws what changed, at most once per animation frame.
  function frame() {
    for (const plot of rollingPlots) {
      if (!plot.dirty) continue;
      plot.dirty = false;
      if (runClockS !== null) plot.buffer.trimBefore(runClockS - WINDOW_S);
      plot.chart.setData(plot.buffer.data());
    }
    if (histogramDirty) {
      histogramDirty = false;
      histogramChart.setData(histogramData);
    }
    requestAnimationFrame(frame);
  }
  requestAnimationFrame(frame);

  // ---- readouts and tables --------------------------------------------------------------------

  function setReadout(id, value, digits, unit, k) {
    const element = $(id);
    element.textContent = value === null || value === undefined ? "– (no command)" : `${formatNumber(value, digits)} ${unit}`;
    element.dataset.value = value === null || value === undefined ? "null" : String(value);
    element.dataset.k = String(k);
  }

  function setPair(id, truth, estimate, k) {
    const element = $(id);
    element.textContent = `${formatNumber(truth, 3)} / ${formatNumber(estimate, 3)} N·m`;
    element.dataset.k = String(k);
  }

  const processRows = new Map();  // role -> newest status message

  function renderProcesses() {
    const roles = [...processRows.keys()].sort((a, b) => {
      const rank = (role) => (ROLE_ORDER.includes(role) ? ROLE_ORDER.indexOf(role) : ROLE_ORDER.length);
      return rank(a) - rank(b) || a.localeCompare(b);
    });
    const body = document.querySelector("#processes tbody");
    body.replaceChildren(...roles.map((role) => {
      const s = processRows.get(role);
      const row = document.createElement("tr");
      row.dataset.role = role;
      const cells = [
        ["role", role], ["state", s.state], ["realtime_settings", s.realtime_settings], ["pid", s.pid],
        ["samples_processed", s.samples_processed], ["deadline_misses", s.deadline_misses],
        ["lost_samples", s.lost_samples], ["watchdog_trips", s.watchdog_trips], ["failed_writes", s.failed_writes],
        ["foreign_inputs", s.foreign_inputs], ["safe_stage", s.safe_stage], ["estop_engaged", s.estop_engaged ? "engaged" : "no"],
      ];
      for (const [field, value] of cells) {
        const cell = document.createElement("td");
        cell.dataset.field = field;
        cell.textContent = value === null || value === undefined ? "–" : String(value);
        if (field === "state") cell.className = "state-" + s.state;
        row.appendChild(cell);
      }
      return row;
    }));
  }

  // ---- channel messages ---------------------------------------------------------------------

  function advanceClock(message) {
    if (typeof message.t_s !== "number") return;
    // A clock going back by more than a sample's worth of jitter is a new run: start afresh.
    if (runClockS !== null && message.t_s < runClockS - 1.0) clearPlots();
    if (runClockS === null || message.t_s > runClockS) {
      runClockS = message.t_s;
      newestK = message.k;
      $("run-clock").textContent = `t = ${runClockS.toFixed(3)} s · k = ${newestK}`;
    }
  }

  function onChannelMessage(name, message) {
    dashboard.latest[name] = message;
    dashboard.messageCounts[name] = (dashboard.messageCounts[name] || 0) + 1;
    lastDataMs = performance.now();
    if (dashboard.connection === "stale") setConnection("connected", connectedText());

    switch (name) {
      case "tracking":
        setReadout("readout-e1_rad", message.e1_rad, 5, "rad", message.k);
        setReadout("readout-e3_rad", message.e3_rad, 5, "rad", message.k);
        break;
      case "disturbances":
        setPair("readout-d1", message.d1_Nm, message.d1_hat_Nm, message.k);
        setPair("readout-d2", message.d2_Nm, message.d2_hat_Nm, message.k);
        break;
      case "torques":
        setReadout("readout-u1_Nm", message.u1_Nm, 3, "N·m", message.k);
        setReadout("readout-u2_Nm", message.u2_Nm, 3, "N·m", message.k);
        break;
      case "latency":
        setReadout("readout-loop_round_trip_us", message.loop_round_trip_us, 1, "µs", message.k);
        setReadout("readout-deadline_misses", message.deadline_misses, 0, "", message.k);
        break;
      case "loop_histogram":
        histogramData = [message.bin_upper_us || [], message.counts || []];
        histogramDirty = true;
        $("histogram-figures").textContent =
          `${message.samples} records · p50 ${formatNumber(message.p50_us, 1)} µs · ` +
          `p99 ${formatNumber(message.p99_us, 1)} µs · max ${formatNumber(message.max_us, 1)} µs`;
        return;
      case "status":
        processRows.set(message.role, message);
        renderProcesses();
        return;
      case "monitor":
        for (const field of ["rows", "samples_lost", "expected_samples", "live_clients", "live_dropped_decimated",
          "live_dropped_backpressure", "live_stall_disconnects", "live_messages_sent"]) {
          const element = $("monitor-" + field);
          element.textContent = message[field] === undefined ? "–" : String(message[field]);
        }
        return;
      default:
        break;
    }
    advanceClock(message);
    // Every plot follows the run clock, whichever channel moved it: a plot whose channel is a
    // message behind still holds only the last WINDOW_S seconds.
    for (const plot of rollingPlots) {
      if (plot.spec.channel === name) {
        plot.buffer.push(message);
        plot.dirty = true;
      }
      if (runClockS !== null && plot.buffer.trimBefore(runClockS - WINDOW_S)) plot.dirty = true;
    }
  }

  // ---- connection ---------------------------------------------------------------------------

  function setConnection(state, text) {
    dashboard.connection = state;
    dashboard.connectionText = text;
    const element = $("connection");
    element.dataset.state = state;
    element.textContent = text;
    document.body.dataset.connection = state;
  }

  function connectedText() {
    return `connected to ${dashboard.serverName || "server"} (ws://${location.host})`;
  }

  const channelsById = new Map();       // channel id -> topic name of an advertised /exo/<name>/json
  const subscriptionNames = new Map();  // subscription id -> channel name
  let nextSubscriptionId = 1;
  let reconnectAttempt = 0;
  const decoder = new TextDecoder();

  function onText(socket, text) {
    let message;
    try {
      message = JSON.parse(text);
    } catch (error) {
      console.warn("exo dashboard: a text frame that is not JSON", error);
      return;
    }
    if (message.op === "serverInfo") {
      if (dashboard.sessionId !== null && message.sessionId !== dashboard.sessionId) clearPlots();
      dashboard.serverName = message.name;
      dashboard.sessionId = message.sessionId;
      setConnection("connected", connectedText());
    } else if (message.op === "advertise") {
      const subscriptions = [];
      for (const channel of message.channels || []) {
        const match = JSON_TOPIC.exec(channel.topic);
        if (!match || channel.encoding !== "json") continue;
        channelsById.set(channel.id, match[1]);
        const id = nextSubscriptionId++;
        subscriptionNames.set(id, match[1]);
        subscriptions.push({ id, channelId: channel.id });
        dashboard.subscribedTopics.push(channel.topic);
      }
      if (subscriptions.length > 0) socket.send(JSON.stringify({ op: "subscribe", subscriptions }));
    } else if (message.op === "unadvertise") {
      for (const id of message.channelIds || []) {
        const name = channelsById.get(id);
        channelsById.delete(id);
        if (name === undefined) continue;
        dashboard.subscribedTopics = dashboard.subscribedTopics.filter((topic) => topic !== `/exo/${name}/json`);
        for (const [subscription, subscribed] of subscriptionNames) {
          if (subscribed === name) subscriptionNames.delete(subscription);
        }
      }
    } else if (message.op === "status") {
      dashboard.serverStatus = message;
      $("server-status").textContent = message.level > 0 ? `server: ${message.message}` : "";
    }
  }

  function onBinary(buffer) {
    if (buffer.byteLength < MESSAGE_DATA_HEADER_BYTES) return;
    const view = new DataView(buffer);
    if (view.getUint8(0) !== OP_MESSAGE_DATA) return;
    const name = subscriptionNames.get(view.getUint32(1, true));
    if (name === undefined) return;
    let message;
    try {
      message = JSON.parse(decoder.decode(new Uint8Array(buffer, MESSAGE_DATA_HEADER_BYTES)));
    } catch (error) {
      console.warn(`exo dashboard: /exo/${name}/json sent a payload that is not JSON`, error);
      return;
    }
    onChannelMessage(name, message);
  }

  function connect() {
    setConnection("connecting", `connecting to ws://${location.host}…`);
    channelsById.clear();
    subscriptionNames.clear();
    dashboard.subscribedTopics = [];
    const socket = new WebSocket("ws://" + location.host, [SUBPROTOCOL]);
    socket.binaryType = "arraybuffer";
    socket.onopen = () => {
      reconnectAttempt = 0;
      dashboard.connects += 1;
      lastDataMs = performance.now();
    };
    socket.onmessage = (event) => {
      if (typeof event.data === "string") onText(socket, event.data);
      else onBinary(event.data);
    };
    socket.onclose = (event) => {
      const delay = RECONNECT_DELAYS_MS[Math.min(reconnectAttempt, RECONNECT_DELAYS_MS.length - 1)];
      reconnectAttempt += 1;
      const reason = event.code === 1006 ? "connection lost or refused" : `closed, code ${event.code}`;
      let remainingS = Math.round(delay / 1000);
      const say = () => setConnection("disconnected",
        `disconnected from ws://${location.host} (${reason}): retrying in ${remainingS} s, attempt ${reconnectAttempt}`);
      say();
      const countdown = setInterval(() => { remainingS = Math.max(0, remainingS - 1); say(); }, 1000);
      setTimeout(() => { clearInterval(countdown); connect(); }, delay);
    };
  }

  // Connected but silent (the run finished, or the monitor stalled): say so.
  setInterval(() => {
    if (dashboard.connection !== "connected" && dashboard.connection !== "stale") return;
    const silentMs = performance.now() - lastDataMs;
    if (silentMs > STALE_AFTER_MS) {
      setConnection("stale", `connected to ${dashboard.serverName || "server"}, no data for ${Math.floor(silentMs / 1000)} s`);
    }
  }, 500);

  $("ws-address").textContent = location.host;
  connect();
})();
