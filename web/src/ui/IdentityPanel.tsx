/**
 * Identity panel for the semantic face: which identity it shows (fixed samples of the prior,
 * random samples, faces from recorded neutrals), interpolation between two, exaggeration, and
 * whether the expression comes from the live face or from 52 grouped blendweight sliders.
 * Writes the page's semantic-face controls; the character and the demos read them.
 */
import { useEffect, useState, useSyncExternalStore } from 'react';
import { sharedFaceModel, type FaceModelStatus } from '../faceModel/client';
import { identityOptions, semanticFaceControls, type DriveMode } from '../faceModel/controls';
import { EXAGGERATION_RANGE } from '../faceModel/identity';
import { BLENDSHAPE_NAMES } from '../geometry/blendshapes';
import './faceModel.css';

/** Slider groups, in face order; `_neutral` is a detector score with no shape and gets none. */
export const BLENDWEIGHT_GROUPS: readonly { readonly label: string; readonly names: readonly string[] }[] = (() => {
  const groups: [string, RegExp][] = [['Brows', /^brow/], ['Eyes', /^eye/], ['Cheeks & nose', /^(cheek|nose)/], ['Jaw', /^jaw/], ['Mouth', /^mouth/]];
  return groups.map(([label, re]) => ({ label, names: BLENDSHAPE_NAMES.filter((n) => re.test(n)) }));
})();

/** The semantic face's model status for React (loading / ready / unavailable with the reason). */
export function useFaceModelStatus(): FaceModelStatus {
  const [status, setStatus] = useState<FaceModelStatus>(() => sharedFaceModel().status);
  useEffect(() => sharedFaceModel().onStatus(setStatus), []);
  return status;
}

export function useSemanticFaceControls() {
  return useSyncExternalStore((cb) => semanticFaceControls.subscribe(cb), () => semanticFaceControls.get());
}

/** The model's state in one line. */
export function FaceModelStatusLine({ status }: { status: FaceModelStatus }) {
  const text =
    status.kind === 'loading' ? 'Loading the semantic face model…'
      : status.kind === 'ready' ? `Face model ${status.info.preset}: ${status.info.nId}-number identity, ${status.info.nExp}-number expression.`
        : status.message;
  return <p className={status.kind === 'unavailable' ? 'fm-error' : 'muted'} data-testid="face-model-status" data-state={status.kind}>{text}</p>;
}

export function IdentityPanel() {
  const c = useSemanticFaceControls();
  const status = useFaceModelStatus();
  // Loading the model is what makes the panel useful; start it when the panel is shown.
  useEffect(() => void sharedFaceModel().start(), []);
  const options = identityOptions(c);
  const set = semanticFaceControls.update.bind(semanticFaceControls);
  const setWeight = (name: string, v: number) =>
    set((cur) => {
      const w = cur.weights.slice();
      w[BLENDSHAPE_NAMES.indexOf(name as (typeof BLENDSHAPE_NAMES)[number])] = v;
      return { weights: w };
    });
  const disabled = status.kind !== 'ready';

  return (
    <div className="identity-panel" data-testid="identity-panel">
      <FaceModelStatusLine status={status} />
      <p className="muted fm-note">Pick “Semantic face” in the Mesh panel to see it. Samples are random identities of the model’s prior (the training identities are not shipped).</p>
      <div className="fm-row">
        <label>Identity
          <select value={c.identityA} onChange={(e) => set({ identityA: e.target.value })} data-testid="identity-a" disabled={disabled}>
            {options.map((o) => <option key={o.key} value={o.key}>{o.label}</option>)}
          </select>
        </label>
        <button
          data-testid="identity-random"
          disabled={disabled}
          onClick={() => set((cur) => {
            // Seeds above the fixed samples', one more per press: a new face, the same on every machine.
            const seed = 1000 + cur.randomSeeds.length + 1;
            return { randomSeeds: [...cur.randomSeeds, seed], identityA: `sample:${seed}` };
          })}
        >Random sample</button>
      </div>
      <div className="fm-row">
        <label>Blend with
          <select value={c.identityB ?? ''} onChange={(e) => set({ identityB: e.target.value || null })} data-testid="identity-b" disabled={disabled}>
            <option value="">— none —</option>
            {options.map((o) => <option key={o.key} value={o.key}>{o.label}</option>)}
          </select>
        </label>
      </div>
      <label className="fm-slider">A ↔ B
        <input type="range" min={0} max={1} step={0.01} value={c.blend} disabled={disabled || !c.identityB}
          onChange={(e) => set({ blend: Number(e.target.value) })} data-testid="identity-blend" />
        <span>{c.blend.toFixed(2)}</span>
      </label>
      <label className="fm-slider">Exaggeration
        <input type="range" min={EXAGGERATION_RANGE.min} max={EXAGGERATION_RANGE.max} step={0.05} value={c.exaggeration} disabled={disabled}
          onChange={(e) => set({ exaggeration: Number(e.target.value) })} data-testid="identity-exaggeration" />
        <span>× {c.exaggeration.toFixed(2)}</span>
      </label>
      <fieldset className="fm-drive" disabled={disabled}>
        <legend>Expression from</legend>
        {(['live', 'sliders'] as DriveMode[]).map((d) => (
          <label key={d}>
            <input type="radio" name="fm-drive" checked={c.drive === d} onChange={() => set({ drive: d })} data-testid={`drive-${d}`} />
            {d === 'live' ? 'live face (performer’s expression on this identity)' : 'blendweight sliders'}
          </label>
        ))}
      </fieldset>
      {c.drive === 'sliders' && (
        <div className="fm-sliders" data-testid="blendweight-sliders">
          <button onClick={() => set({ weights: new Float32Array(BLENDSHAPE_NAMES.length) })} data-testid="sliders-reset">Reset all to 0</button>
          {BLENDWEIGHT_GROUPS.map((g) => (
            <details key={g.label} open={g.label === 'Jaw' || g.label === 'Mouth'}>
              <summary>{g.label}</summary>
              {g.names.map((name) => {
                const v = c.weights[BLENDSHAPE_NAMES.indexOf(name as (typeof BLENDSHAPE_NAMES)[number])];
                return (
                  <label key={name} className="fm-slider fm-bs">
                    <span className="fm-bs-name">{name}</span>
                    <input type="range" min={0} max={1} step={0.01} value={v} onChange={(e) => setWeight(name, Number(e.target.value))} data-testid={`bs-slider-${name}`} />
                    <span>{v.toFixed(2)}</span>
                  </label>
                );
              })}
            </details>
          ))}
        </div>
      )}
    </div>
  );
}
