// CPU time of the browser's processes by Chromium process type (browser, renderer, gpu-process,
// utility), read from /proc: what a benchmark phase cost beyond the page's own timings. With
// software WebGL (SwiftShader, --disable-gpu) the GPU process rasterises and composites on the CPU,
// work no stage timing inside the page sees. Linux only; elsewhere every reading is empty.
import fs from 'node:fs';

/** Cumulative user + system CPU seconds per Chromium process type, now. */
export function chromiumCpuSeconds() {
  const out = {};
  let pids = [];
  try {
    pids = fs.readdirSync('/proc').filter((d) => /^\d+$/.test(d));
  } catch {
    return out;
  }
  const tick = 100; // USER_HZ: /proc/<pid>/stat counts in clock ticks of 1/100 s on Linux
  for (const pid of pids) {
    try {
      const cmd = fs.readFileSync(`/proc/${pid}/cmdline`, 'utf8');
      if (!/chrom/i.test(cmd.split('\0')[0] ?? '')) continue;
      const type = cmd.match(/--type=([a-z-]+)/)?.[1] ?? 'browser';
      // Fields after the command name in parentheses: utime and stime are the 12th and 13th.
      const fields = fs.readFileSync(`/proc/${pid}/stat`, 'utf8').split(') ')[1].split(' ');
      out[type] = (out[type] ?? 0) + (Number(fields[11]) + Number(fields[12])) / tick;
    } catch {
      // The process ended between listing and reading: it no longer costs anything.
    }
  }
  return out;
}

/** Cores used per process type between two readings `seconds` apart. */
export function coresBetween(before, after, seconds) {
  return Object.fromEntries(Object.keys(after).map((k) => [k, (after[k] - (before[k] ?? 0)) / seconds]));
}
