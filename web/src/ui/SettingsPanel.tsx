/** Tracking, smoothing and overlay settings. Changes apply live and persist. */
import { useEffect, useState } from 'react';
import { api, type CanonicalModelList } from '../api/client';
import type { Settings } from '../state/settings';

interface Props {
  settings: Settings;
  onChange: (s: Settings) => void;
}

export function SettingsPanel({ settings: s, onChange }: Props) {
  const set = <K extends keyof Settings>(k: K, v: Settings[K]) => onChange({ ...s, [k]: v });
  // User-trained networks in the data folder (python -m training.cnn.export --install); none without a server.
  const [userModels, setUserModels] = useState<CanonicalModelList['models']>([]);
  useEffect(() => {
    let live = true;
    api.listCanonicalModels().then((l) => live && setUserModels(l.models), () => live && setUserModels([]));
    return () => void (live = false);
  }, []);
  const chosenUser = s.canonicalModel.startsWith('user:') && !userModels.some((m) => `user:${m.id}` === s.canonicalModel);
  return (
    <div className="settings" data-testid="settings">
      <fieldset>
        <legend>Overlay</legend>
        <label><input type="checkbox" checked={s.showPoints} onChange={(e) => set('showPoints', e.target.checked)} /> Landmark points <kbd>P</kbd></label>
        <label><input type="checkbox" checked={s.showMesh} onChange={(e) => set('showMesh', e.target.checked)} /> Tessellated mesh <kbd>M</kbd></label>
        <label><input type="checkbox" checked={s.showAxes} onChange={(e) => set('showAxes', e.target.checked)} /> Head-pose axes <kbd>A</kbd></label>
      </fieldset>
      <fieldset>
        <legend>Tracking</legend>
        <label>
          Delegate{' '}
          <select value={s.delegate} onChange={(e) => set('delegate', e.target.value as Settings['delegate'])} data-testid="delegate">
            <option value="CPU">CPU (recommended)</option>
            <option value="GPU">GPU (WebGL; slower and different without a real GPU)</option>
          </select>
        </label>
        <label>
          Canonical expressions{' '}
          <select value={s.canonicalModel} onChange={(e) => set('canonicalModel', e.target.value as Settings['canonicalModel'])} data-testid="canonical-model">
            <option value="face-expression">face-api FaceExpressionNet (default)</option>
            <option value="fer">fer mini-Xception (FER2013, 64×64 grey)</option>
            {userModels.map((m) => <option key={m.id} value={`user:${m.id}`}>{m.name} (yours)</option>)}
            {chosenUser && <option value={s.canonicalModel}>{s.canonicalModel.slice(5)} (not available)</option>}
            <option value="off">Off</option>
          </select>
        </label>
        <label>
          Faces to look for{' '}
          <select value={s.maxFaces} onChange={(e) => set('maxFaces', Number(e.target.value))}>
            {[1, 2, 3, 4].map((n) => <option key={n} value={n}>{n}</option>)}
          </select>
        </label>
        <label>
          Face to track{' '}
          <select value={s.faceSelection} onChange={(e) => set('faceSelection', e.target.value as Settings['faceSelection'])} data-testid="face-selection">
            <option value="largest">Largest</option>
            <option value="central">Most central</option>
            <option value="screenLeft">Leftmost on screen</option>
            <option value="screenRight">Rightmost on screen</option>
          </select>
        </label>
        <label><input type="checkbox" checked={s.mirror} onChange={(e) => set('mirror', e.target.checked)} /> Mirror (characters copy you like a mirror)</label>
        <label><input type="checkbox" checked={s.trackingOnly} onChange={(e) => set('trackingOnly', e.target.checked)} /> Tracking only (hide characters) <kbd>T</kbd></label>
      </fieldset>
      <fieldset>
        <legend>Smoothing (One Euro filter)</legend>
        <label><input type="checkbox" checked={s.smoothingEnabled} onChange={(e) => set('smoothingEnabled', e.target.checked)} /> Smooth motion</label>
        <label>
          Min cutoff {s.minCutoffHz.toFixed(2)} Hz — lower is steadier at rest
          <input type="range" min={0.1} max={8} step={0.05} value={s.minCutoffHz} onChange={(e) => set('minCutoffHz', Number(e.target.value))} disabled={!s.smoothingEnabled} />
        </label>
        <label>
          Speed response β {s.beta.toFixed(2)} — higher lags less in fast motion
          <input type="range" min={0} max={5} step={0.05} value={s.beta} onChange={(e) => set('beta', Number(e.target.value))} disabled={!s.smoothingEnabled} />
        </label>
      </fieldset>
    </div>
  );
}
