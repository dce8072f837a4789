// The slow machine, reproducibly: `MIMIC_E2E_SLOW=4 npm test` (or `npm run test:e2e`) runs the
// end-to-end suite — the test runner, the server, its training workers and every Chromium it
// launches — on 1/4 of this machine's CPU. Machines of the same kind differ by 3x or more; a test
// that passes only on a fast, idle one is a broken test, and this is how we show ours are not.
//
// How: a cgroup (v1 `cpu` controller, or v2) with a CFS quota of nproc / N cores, which limits
// every thread of every process inside it together, workers and WebAssembly included. Where the
// cgroup cannot be made (no root, read-only /sys/fs/cgroup), the fallback pins the run to one core
// with busy loops beside it on the same core, which is cruder (the share depends on how many
// threads are runnable) and says so.
import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

const CGROUP_V1 = '/sys/fs/cgroup/cpu';
const CGROUP_V2 = '/sys/fs/cgroup';
const NAME = 'mimic-slow';
// A short period keeps the throttled stalls short (20 ms), closer to a slow CPU than to a paused one.
const PERIOD_US = 20_000;

/** The slow-down factor asked for (1 = off). Throws a message for anything but a number >= 1. */
export function slowFactor(env = process.env) {
  const raw = env.MIMIC_E2E_SLOW;
  if (raw === undefined || raw === '' || raw === '0' || raw === '1') return 1;
  const n = Number(raw);
  if (!Number.isFinite(n) || n < 1) throw new Error(`MIMIC_E2E_SLOW must be a number >= 1 (the CPU slow-down factor, e.g. 4), not ${JSON.stringify(raw)}`);
  return n;
}

function writable(dir) {
  try {
    fs.accessSync(dir, fs.constants.W_OK);
    return true;
  } catch {
    return false;
  }
}

/** Make (or reuse) the quota cgroup; returns { procs, describe } or null when this machine does not allow it. */
function quotaCgroup(factor) {
  const cores = os.availableParallelism();
  const quota = Math.max(1000, Math.round((PERIOD_US * cores) / factor));
  const v1 = path.join(CGROUP_V1, NAME);
  const v2 = path.join(CGROUP_V2, NAME);
  try {
    if (fs.existsSync(path.join(CGROUP_V1, 'cpu.cfs_quota_us')) && writable(CGROUP_V1)) {
      fs.mkdirSync(v1, { recursive: true });
      fs.writeFileSync(path.join(v1, 'cpu.cfs_period_us'), String(PERIOD_US));
      fs.writeFileSync(path.join(v1, 'cpu.cfs_quota_us'), String(quota));
      return { procs: path.join(v1, 'cgroup.procs'), stat: path.join(v1, 'cpu.stat'), describe: `cgroup ${v1}: ${quota / PERIOD_US} of ${cores} cores (CFS quota ${quota} µs per ${PERIOD_US} µs)` };
    }
    if (fs.existsSync(path.join(CGROUP_V2, 'cgroup.controllers')) && writable(CGROUP_V2)) {
      fs.mkdirSync(v2, { recursive: true });
      fs.writeFileSync(path.join(v2, 'cpu.max'), `${quota} ${PERIOD_US}`);
      return { procs: path.join(v2, 'cgroup.procs'), stat: path.join(v2, 'cpu.stat'), describe: `cgroup ${v2}: ${quota / PERIOD_US} of ${cores} cores (cpu.max ${quota} ${PERIOD_US})` };
    }
  } catch {
    // Not allowed here (a container without write access to its cgroups): the fallback below.
  }
  return null;
}

/** `nr_throttled` of the cgroup: evidence in the log that the quota really bit. */
function throttledPeriods(stat) {
  try {
    const m = /nr_throttled (\d+)/.exec(fs.readFileSync(stat, 'utf8'));
    return m ? Number(m[1]) : null;
  } catch {
    return null;
  }
}

/**
 * Run `cmd args` (inheriting stdio) on 1/factor of the CPU, and resolve with its exit status.
 * With factor 1 it simply runs the command.
 */
export async function runSlowed(cmd, args, { factor = slowFactor(), env = process.env, cwd } = {}) {
  const wait = (child) => new Promise((resolve) => child.on('exit', (code, signal) => resolve(code ?? (signal ? 1 : 0))));
  if (factor <= 1) return wait(spawn(cmd, args, { stdio: 'inherit', env, cwd }));
  const cg = quotaCgroup(factor);
  if (cg) {
    console.log(`[slow] MIMIC_E2E_SLOW=${factor}: ${cg.describe}`);
    // The shell joins the cgroup first, then becomes the command: every child it starts inherits it.
    const child = spawn('sh', ['-c', `echo $$ > "$0" && exec "$@"`, cg.procs, cmd, ...args], { stdio: 'inherit', env, cwd });
    const code = await wait(child);
    console.log(`[slow] the quota throttled ${throttledPeriods(cg.stat) ?? '?'} periods`);
    try {
      fs.rmdirSync(path.dirname(cg.procs)); // empty once the run is over; a straggler keeps it
    } catch {
      // still in use: harmless, the next run reuses it
    }
    return code;
  }
  // Fallback: one core of `cores`, shared with busy loops: a single runnable thread of ours then
  // gets 1 / (cores * (loops + 1)) of the machine, so loops = factor / cores - 1.
  const cores = os.availableParallelism();
  const cpu = cores - 1;
  const loops = Math.max(0, Math.round(factor / cores) - 1);
  const hasTaskset = spawnSync('taskset', ['--version']).status === 0;
  if (!hasTaskset) throw new Error('MIMIC_E2E_SLOW needs a writable cgroup or the taskset command (util-linux)');
  console.log(`[slow] MIMIC_E2E_SLOW=${factor}: no writable cgroup here; pinning to CPU ${cpu} with ${loops} busy loop(s) beside it (approximate)`);
  const burners = Array.from({ length: loops }, () => spawn('taskset', ['-c', String(cpu), process.execPath, '-e', 'for(;;){}'], { stdio: 'ignore' }));
  try {
    return await wait(spawn('taskset', ['-c', String(cpu), cmd, ...args], { stdio: 'inherit', env, cwd }));
  } finally {
    for (const b of burners) b.kill('SIGKILL');
  }
}
