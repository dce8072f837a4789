/**
 * The seed's claims side by side, VAE (left) against the linear blendshape baseline (right) on the
 * same identity: (a) one blendweight swept from −2.5 to 2.5 (Fig. 4: the linear model keeps
 * extrapolating the delta, the VAE stays a face), (b) mouthLeft + mouthRight together (Fig. 5:
 * linear deltas cancel, the VAE stretches the mouth), (c) interpolation between two identities
 * (Fig. 6: codes vs a straight blend of the two neutral meshes). Heat and numbers show where and
 * by how much the two disagree.
 */
import { useEffect, useRef, useState } from 'react';
import { FacePreview } from '../characters/mesh/facePreview';
import { vertexHash } from '../characters/mesh/semanticFaceGeometry';
import { sharedFaceModel } from '../faceModel/client';
import { lerpArrays, mouthWidthCm, sweepValue, vertexDistances, weightsWith } from '../faceModel/compare';
import { effectiveIdentity, identityCode, identityOptions } from '../faceModel/controls';
import { linearDecode } from '../faceModel/linear';
import { BLENDSHAPE_NAMES } from '../geometry/blendshapes';
import { useFaceModelStatus, useSemanticFaceControls } from './IdentityPanel';

type Demo = 'sweep' | 'superposition' | 'interpolation';
const DEMOS: { id: Demo; label: string }[] = [
  { id: 'sweep', label: 'Blendweight sweep −2.5…2.5 (Fig. 4)' },
  { id: 'superposition', label: 'mouthLeft + mouthRight (Fig. 5)' },
  { id: 'interpolation', label: 'Identity interpolation (Fig. 6)' },
];
/** Disagreement that shows fully red, mm. */
const HEAT_FULL_MM = 5;
const SWEEP_PERIOD_MS = 6000;

interface Result {
  vae: Float32Array;
  other: Float32Array | null;
  text: string;
}

async function neutralOf(zId: Float32Array): Promise<Float32Array> {
  return (await sharedFaceModel().decode({ kind: 'weights', weights: new Float32Array(BLENDSHAPE_NAMES.length) }, zId)).vertices;
}

export function FaceModelDemos() {
  const status = useFaceModelStatus();
  const controls = useSemanticFaceControls();
  const [demo, setDemo] = useState<Demo>('sweep');
  const [name, setName] = useState('jawOpen');
  const [value, setValue] = useState(1);
  const [playing, setPlaying] = useState(false);
  const [left, setLeft] = useState(1);
  const [right, setRight] = useState(1);
  const [idA, setIdA] = useState('sample:1');
  const [idB, setIdB] = useState('sample:2');
  const [t, setT] = useState(0.5);
  const [text, setText] = useState('');
  const [error, setError] = useState<string | null>(null);
  const root = useRef<HTMLDivElement>(null);
  const vaeHost = useRef<HTMLDivElement>(null);
  const otherHost = useRef<HTMLDivElement>(null);
  const views = useRef<{ vae: FacePreview; other: FacePreview | null } | null>(null);
  const runner = useRef<{ busy: boolean; next: (() => Promise<Result>) | null }>({ busy: false, next: null });
  const info = status.kind === 'ready' ? status.info : null;

  useEffect(() => {
    if (!info?.triangles || !vaeHost.current || !otherHost.current) return;
    const vae = new FacePreview(vaeHost.current, 'vae', info.reference, info.triangles);
    const other = new FacePreview(otherHost.current, 'linear', info.reference, info.triangles);
    views.current = { vae, other };
    const ro = new ResizeObserver(() => {
      vae.resize(vaeHost.current?.clientWidth ?? 150, vaeHost.current?.clientHeight ?? 150);
      other.resize(otherHost.current?.clientWidth ?? 150, otherHost.current?.clientHeight ?? 150);
    });
    ro.observe(vaeHost.current);
    return () => {
      ro.disconnect();
      vae.dispose();
      other.dispose();
      views.current = null;
    };
  }, [info]);

  // Auto-play: the sweep's value or the interpolation's t follows a triangle wave.
  useEffect(() => {
    if (!playing) return;
    let raf = 0;
    const t0 = performance.now() - (demo === 'sweep' ? ((value + 2.5) / 5) * (SWEEP_PERIOD_MS / 2) : t * (SWEEP_PERIOD_MS / 2));
    const tick = (now: number) => {
      if (demo === 'sweep') setValue(Math.round(sweepValue(now - t0, SWEEP_PERIOD_MS) * 100) / 100);
      else if (demo === 'interpolation') setT(Math.round(sweepValue(now - t0, SWEEP_PERIOD_MS, 0, 1) * 100) / 100);
      raf = requestAnimationFrame(tick);
    };
    raf = requestAnimationFrame(tick);
    return () => cancelAnimationFrame(raf);
    // eslint-disable-next-line react-hooks/exhaustive-deps
  }, [playing, demo]);

  useEffect(() => {
    if (!info) return;
    const linear = info.linearDeltas ? { deltas: info.linearDeltas, nVertices: info.nVertices } : null;
    const client = sharedFaceModel();
    const names = info.blendshapeNames;
    const compute = async (): Promise<Result> => {
      if (demo === 'interpolation') {
        const za = identityCode(controls, idA, info.nId) ?? new Float32Array(info.nId);
        const zb = identityCode(controls, idB, info.nId) ?? new Float32Array(info.nId);
        const [vae, na, nb] = await Promise.all([neutralOf(lerpArrays(za, zb, t)), neutralOf(za), neutralOf(zb)]);
        const other = lerpArrays(na, nb, t);
        const d = vertexDistances(vae, other);
        return { vae, other, text: `t = ${t.toFixed(2)} · code blend vs mesh blend: mean ${d.meanMm.toFixed(2)} mm, max ${d.maxMm.toFixed(2)} mm · face height VAE ${height(vae).toFixed(2)} cm, mesh blend ${height(other).toFixed(2)} cm` };
      }
      const w = demo === 'sweep' ? weightsWith(names, { [name]: value }) : weightsWith(names, { mouthLeft: left, mouthRight: right });
      const zId = effectiveIdentity(controls, info.nId);
      const [vae, neutral] = await Promise.all([client.decode({ kind: 'weights', weights: w }, zId).then((f) => f.vertices), neutralOf(zId)]);
      const other = linear ? linearDecode(linear, neutral, w) : null;
      const what = demo === 'sweep' ? `${name} = ${value.toFixed(2)}` : `mouthLeft ${left.toFixed(2)} + mouthRight ${right.toFixed(2)}`;
      if (!other) return { vae, other, text: `${what} · linear baseline unavailable: ${info.linearError ?? 'no linear.bin'}` };
      const d = vertexDistances(vae, other);
      const mouth = demo === 'superposition'
        ? ` · mouth width: neutral ${mouthWidthCm(neutral).toFixed(2)} cm, VAE ${mouthWidthCm(vae).toFixed(2)} cm, linear ${mouthWidthCm(other).toFixed(2)} cm`
        : ` · largest move from neutral: VAE ${vertexDistances(vae, neutral).maxMm.toFixed(1)} mm, linear ${vertexDistances(other, neutral).maxMm.toFixed(1)} mm`;
      return { vae, other, text: `${what} · VAE vs linear: mean ${d.meanMm.toFixed(2)} mm, max ${d.maxMm.toFixed(2)} mm${mouth}` };
    };
    // Latest wins: while one computation runs, only the newest request waits.
    const r = runner.current;
    const run = (job: () => Promise<Result>) => {
      r.busy = true;
      job()
        .then((res) => {
          const v = views.current;
          const heat = res.other ? vertexDistances(res.vae, res.other).perVertexMm.map((mm) => mm / HEAT_FULL_MM) : null;
          v?.vae.show(res.vae, heat);
          if (res.other) v?.other?.show(res.other, heat);
          setText(res.text);
          setError(null);
          root.current?.setAttribute('data-vae-hash', vertexHash(res.vae));
          root.current?.setAttribute('data-linear-hash', res.other ? vertexHash(res.other) : '');
        })
        .catch((err: unknown) => setError(err instanceof Error ? err.message : String(err)))
        .finally(() => {
          const next = r.next;
          r.next = null;
          if (next) run(next);
          else r.busy = false;
        });
    };
    if (r.busy) r.next = compute;
    else run(compute);
  }, [info, controls, demo, name, value, left, right, idA, idB, t]);

  const options = identityOptions(controls);
  const names = BLENDSHAPE_NAMES.filter((n) => n !== '_neutral');
  return (
    <div className="fm-demos" ref={root} data-testid="face-model-demos" data-demo={demo} data-value={demo === 'sweep' ? value.toFixed(2) : demo === 'interpolation' ? t.toFixed(2) : ''}>
      {status.kind !== 'ready' && <p className={status.kind === 'unavailable' ? 'fm-error' : 'muted'} data-testid="demos-status">{status.kind === 'unavailable' ? status.message : 'Loading the semantic face model…'}</p>}
      <select value={demo} onChange={(e) => { setPlaying(false); setDemo(e.target.value as Demo); }} data-testid="demo-select" aria-label="Demo">
        {DEMOS.map((d) => <option key={d.id} value={d.id}>{d.label}</option>)}
      </select>
      {demo === 'sweep' && (
        <>
          <div className="fm-row">
            <label>Blendweight
              <select value={name} onChange={(e) => setName(e.target.value)} data-testid="sweep-name">
                {names.map((n) => <option key={n} value={n}>{n}</option>)}
              </select>
            </label>
            <button onClick={() => setPlaying((p) => !p)} data-testid="sweep-play">{playing ? 'Pause' : 'Play sweep'}</button>
          </div>
          <label className="fm-slider">Weight
            <input type="range" min={-2.5} max={2.5} step={0.05} value={value} onChange={(e) => { setPlaying(false); setValue(Number(e.target.value)); }} data-testid="sweep-value" />
            <span>{value.toFixed(2)}</span>
          </label>
        </>
      )}
      {demo === 'superposition' && (
        <>
          <label className="fm-slider">mouthLeft
            <input type="range" min={0} max={1} step={0.05} value={left} onChange={(e) => setLeft(Number(e.target.value))} data-testid="super-left" />
            <span>{left.toFixed(2)}</span>
          </label>
          <label className="fm-slider">mouthRight
            <input type="range" min={0} max={1} step={0.05} value={right} onChange={(e) => setRight(Number(e.target.value))} data-testid="super-right" />
            <span>{right.toFixed(2)}</span>
          </label>
        </>
      )}
      {demo === 'interpolation' && (
        <>
          <div className="fm-row">
            <label>From
              <select value={idA} onChange={(e) => setIdA(e.target.value)} data-testid="interp-a">
                {options.map((o) => <option key={o.key} value={o.key}>{o.label}</option>)}
              </select>
            </label>
            <label>To
              <select value={idB} onChange={(e) => setIdB(e.target.value)} data-testid="interp-b">
                {options.map((o) => <option key={o.key} value={o.key}>{o.label}</option>)}
              </select>
            </label>
            <button onClick={() => setPlaying((p) => !p)} data-testid="interp-play">{playing ? 'Pause' : 'Play'}</button>
          </div>
          <label className="fm-slider">t
            <input type="range" min={0} max={1} step={0.01} value={t} onChange={(e) => { setPlaying(false); setT(Number(e.target.value)); }} data-testid="interp-t" />
            <span>{t.toFixed(2)}</span>
          </label>
        </>
      )}
      <div className="fm-views">
        <div className="fm-view" ref={vaeHost}><span className="fm-view-label">VAE{demo === 'interpolation' ? ' (codes blended)' : ''}</span></div>
        <div className="fm-view" ref={otherHost}><span className="fm-view-label">{demo === 'interpolation' ? 'Neutral meshes blended' : 'Linear blendshapes'}</span></div>
      </div>
      <p className="fm-numbers" data-testid="demo-numbers">{text}</p>
      <p className="muted fm-note">Red: where the two differ (full red at {HEAT_FULL_MM} mm). The model was trained on weights in 0…1; beyond that both extrapolate.</p>
      {error && <p className="fm-error" data-testid="demo-error">{error}</p>}
    </div>
  );
}

function height(v: Float32Array): number {
  let lo = Infinity;
  let hi = -Infinity;
  for (let i = 1; i < v.length; i += 3) {
    if (v[i] < lo) lo = v[i];
    if (v[i] > hi) hi = v[i];
  }
  return hi - lo;
}
