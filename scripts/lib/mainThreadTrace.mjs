// Main-thread task lengths from Chromium's own trace (CDP Tracing, category "toplevel"): every
// task on the page's renderer main thread with its wall time (dur) and its thread CPU time (tdur).
// On a shared, loaded machine a task's wall time includes the time its thread waited for a core;
// CPU time is what the task itself cost. Caveat: a task blocked on a synchronous GPU-process call
// (e.g. a shader link status) waits without using CPU, so only wall time shows that.

// A task's outermost slice ("RunTask" before Chromium's move to Perfetto names).
const TASK_NAMES = new Set(['ThreadControllerImpl::RunTask', 'RunTask']);

/** Start tracing `page`; resolves with stop() → { tasks, maxWallMs, maxCpuMs, over100WallMs, over100CpuMs }. */
export async function traceMainThread(page) {
  const cdp = await page.context().newCDPSession(page);
  const events = [];
  cdp.on('Tracing.dataCollected', (e) => {
    for (const ev of e.value) if ((ev.ph === 'X' && TASK_NAMES.has(ev.name)) || ev.ph === 'M') events.push(ev);
  });
  await cdp.send('Tracing.start', { traceConfig: { includedCategories: ['toplevel'], recordMode: 'recordContinuously' }, transferMode: 'ReportEvents' });
  return async function stop() {
    const complete = new Promise((resolve) => cdp.once('Tracing.tracingComplete', resolve));
    await cdp.send('Tracing.end');
    await complete;
    await cdp.detach();
    const mains = new Set(events.filter((e) => e.ph === 'M' && e.name === 'thread_name' && e.args?.name === 'CrRendererMain').map((e) => `${e.pid}:${e.tid}`));
    const byThread = new Map();
    for (const e of events) {
      const key = `${e.pid}:${e.tid}`;
      if (e.ph !== 'X' || !mains.has(key)) continue;
      if (!byThread.has(key)) byThread.set(key, []);
      byThread.get(key).push(e);
    }
    // The page's renderer is the busiest main thread (others are idle helper pages, if any).
    const tasks = [...byThread.values()].sort((a, b) => b.length - a.length)[0] ?? [];
    const wall = tasks.map((e) => (e.dur ?? 0) / 1000);
    const cpu = tasks.map((e) => (e.tdur ?? e.dur ?? 0) / 1000);
    return {
      tasks: tasks.length,
      maxWallMs: Math.max(0, ...wall),
      maxCpuMs: Math.max(0, ...cpu),
      over100WallMs: wall.filter((d) => d > 100).length,
      over100CpuMs: cpu.filter((d) => d > 100).length,
    };
  };
}
