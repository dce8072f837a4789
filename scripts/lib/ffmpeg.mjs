// Video decoding with the ffmpeg binary shipped by the PyPI package imageio-ffmpeg (installed in
// .venv by setup), so users need no system ffmpeg.
import { spawn, spawnSync } from 'node:child_process';
import { PYTHON } from './setup.mjs';

export function ffmpegPath() {
  const r = spawnSync(PYTHON, ['-c', 'import imageio_ffmpeg; print(imageio_ffmpeg.get_ffmpeg_exe())'], { encoding: 'utf8' });
  if (r.status !== 0) throw new Error('the ffmpeg binary from imageio-ffmpeg is missing: run npm run setup');
  return r.stdout.trim();
}

/** Width and height of a video's first stream, parsed from ffmpeg's description of the input. */
export function probeVideo(ffmpeg, file) {
  const r = spawnSync(ffmpeg, ['-hide_banner', '-i', file], { encoding: 'utf8' });
  const m = /Stream #\S+.*Video: .*?, (\d{2,5})x(\d{2,5})[\s,\[]/.exec(r.stderr);
  if (!m) {
    const reason = /(No such file|Invalid data|could not find codec|does not contain any stream)[^\n]*/i.exec(r.stderr)?.[0];
    throw new Error(`${file} has no video stream ffmpeg can read${reason ? ` (${reason})` : ''}`);
  }
  return { width: Number(m[1]), height: Number(m[2]) };
}

/**
 * Decode every frame (no drops, no duplicates: passthrough timing) to RGBA, with each frame's
 * presentation time read from ffmpeg's showinfo filter. Yields { index, timestampMs, data }.
 */
export async function* decodeFrames(ffmpeg, file, { width, height }) {
  const frameBytes = width * height * 4;
  const proc = spawn(ffmpeg, ['-hide_banner', '-nostats', '-i', file, '-an', '-vf', 'showinfo', '-fps_mode', 'passthrough',
    '-f', 'rawvideo', '-pix_fmt', 'rgba', '-'], { stdio: ['ignore', 'pipe', 'pipe'] });
  const pts = [];
  let stderrTail = '';
  let partial = '';
  proc.stderr.setEncoding('utf8');
  proc.stderr.on('data', (chunk) => {
    stderrTail = (stderrTail + chunk).slice(-4000);
    const lines = (partial + chunk).split('\n');
    partial = lines.pop();
    for (const line of lines) {
      const m = /\bn:\s*(\d+)\b.*\bpts_time:\s*(-?[\d.]+)/.exec(line);
      if (m) pts[Number(m[1])] = Number(m[2]) * 1000;
    }
  });
  const exited = new Promise((resolve) => proc.on('close', resolve));
  let buf = Buffer.alloc(0);
  let index = 0;
  let finished = false;
  try {
    for await (const chunk of proc.stdout) {
      buf = buf.length ? Buffer.concat([buf, chunk]) : chunk;
      while (buf.length >= frameBytes) {
        const data = Buffer.from(buf.subarray(0, frameBytes));
        buf = buf.subarray(frameBytes);
        // showinfo prints before the frame is written; wait briefly if the pipes raced.
        for (let i = 0; pts[index] === undefined && i < 200; i++) await new Promise((r) => setTimeout(r, 5));
        yield { index, timestampMs: pts[index] ?? (index * 1000) / 30, data };
        index++;
      }
    }
    finished = true;
  } finally {
    // A consumer that stops early (--max-frames) must not leave ffmpeg blocked on a full pipe,
    // which would keep the process alive forever.
    if (!finished && proc.exitCode === null) proc.kill('SIGKILL');
  }
  if (!finished) return;
  const code = await exited;
  if (code !== 0) throw new Error(`ffmpeg failed on ${file} (exit ${code}): ${stderrTail.split('\n').slice(-3).join(' ')}`);
}
