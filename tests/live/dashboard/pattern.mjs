// The values exo-dashboard-fixture publishes for sample k (dashboard_fixture.cpp states the same).
const wave = (frequencyHz, tS) => 2 * Math.PI * frequencyHz * tS;

export const commandMissing = (k) => k % 2000 >= 1800;

export const roundTripUs = (k) => (commandMissing(k) ? null : 200 + ((37 * k) % 101));

export function expected(k) {
  const tS = k * 0.001;
  const missing = commandMissing(k);
  return {
    tracking: { k, t_s: tS, e1_rad: 0.02 * Math.sin(wave(1.0, tS)), e3_rad: -0.03 * Math.cos(wave(0.7, tS)) },
    disturbances: {
      k, t_s: tS,
      d1_Nm: 3 * Math.sin(wave(0.4, tS)), d2_Nm: 2 * Math.cos(wave(0.3, tS)),
      d1_hat_Nm: 3 * Math.sin(wave(0.4, tS - 0.05)), d2_hat_Nm: 2 * Math.cos(wave(0.3, tS - 0.05)),
    },
    torques: {
      k, t_s: tS,
      u1_Nm: missing ? null : 12 * Math.sin(wave(0.25, tS)) + 2 * Math.sin(wave(3.0, tS)),
      u2_Nm: missing ? null : -8 * Math.cos(wave(0.25, tS)),
    },
    latency: { k, t_s: tS, loop_round_trip_us: roundTripUs(k), deadline_misses: Math.floor(k / 1500) },
  };
}

// The loop_histogram message the fixture publishes at sample k: 10 µs bins of samples 0..k.
export function expectedHistogram(k) {
  const counts = new Map();
  let samples = 0;
  let maxUs = 0;
  for (let j = 0; j <= k; ++j) {
    const us = roundTripUs(j);
    if (us === null) continue;
    const bin = Math.floor(us / 10);
    counts.set(bin, (counts.get(bin) || 0) + 1);
    samples += 1;
    maxUs = Math.max(maxUs, us);
  }
  const bins = [...counts.keys()].sort((a, b) => a - b);
  const quantile = (q) => {
    let seen = 0;
    for (const bin of bins) {
      seen += counts.get(bin);
      if (seen >= q * samples) return (bin + 1) * 10;
    }
    return null;
  };
  return {
    samples, p50_us: quantile(0.5), p99_us: quantile(0.99), max_us: maxUs,
    bin_upper_us: bins.map((bin) => (bin + 1) * 10), counts: bins.map((bin) => counts.get(bin)),
  };
}

export const roles = ["plant", "observer", "controller", "monitor"];
export const realtimeSettings = {
  plant: "SCHED_FIFO priority 80, CPU 1, memory locked",
  observer: "SCHED_FIFO priority 79, CPU 1, memory locked",
  controller: "SCHED_FIFO priority 78, CPU 1, memory locked",
  monitor: "none (best effort)",
};
