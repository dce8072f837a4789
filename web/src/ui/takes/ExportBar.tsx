/**
 * Export a take: the format, the character it is rendered on (video, PNG, GLB), the background,
 * then a progress bar with Cancel, and a download link when it is done. Errors (an empty take, a
 * character that no longer exists, a cutout for GLB) say what to pick instead.
 */
import { useEffect, useRef, useState } from 'react';
import type { Take } from '../../takes/format';
import { allCharacters, characterExists } from '../../takes/characters';
import type { ExpressionBindings } from '../../characters/expressionBindings';
import { exportTake, EXPORT_FORMATS, GLB_CHARACTERS, hasGlbWriter, type ExportFormat } from '../../takes/export';

const FORMAT_LABELS: Record<ExportFormat, string> = {
  webm: 'WebM video',
  'png-zip': 'PNG sequence (zip)',
  glb: 'GLB (mesh + animation)',
  csv: 'Live Link Face CSV',
  json: 'Take JSON',
};

const NEEDS_CHARACTER: readonly ExportFormat[] = ['webm', 'png-zip', 'glb'];

interface Props {
  take: Take;
  cutoutId: string;
  meshId: string;
  /** The cutout's artwork per expression (the open set's bindings), as the live view uses them. */
  bindings?: ExpressionBindings;
}

export function ExportBar({ take, cutoutId, meshId, bindings }: Props) {
  const [format, setFormat] = useState<ExportFormat>('webm');
  const characters = allCharacters();
  const recorded = characterExists(take.character) ? `${take.character.kind}:${take.character.id}` : `cutout:${cutoutId}`;
  const [character, setCharacter] = useState(recorded);
  const [background, setBackground] = useState<'transparent' | 'colour'>('transparent');
  const [colour, setColour] = useState('#00b140');
  const [progress, setProgress] = useState<number | null>(null);
  const [result, setResult] = useState<{ url: string; fileName: string; sizeBytes: number; seconds: number; notes: readonly string[] } | null>(null);
  const [error, setError] = useState<string | null>(null);
  const abort = useRef<AbortController | null>(null);

  // GLB is written for some meshes only: switching to it picks the mesh on screen if it has a writer, else Mochi.
  useEffect(() => {
    if (format !== 'glb' || hasGlbWriter(character)) return;
    setCharacter(hasGlbWriter(`mesh:${meshId}`) ? `mesh:${meshId}` : `mesh:${GLB_CHARACTERS[0]}`);
  }, [format, character, meshId]);
  // Leaving the take cancels a running export; a replaced result frees its file.
  useEffect(() => () => abort.current?.abort(), []);
  useEffect(() => () => {
    if (result) URL.revokeObjectURL(result.url);
  }, [result]);

  const run = async () => {
    setError(null);
    setResult(null);
    setProgress(0);
    const ac = new AbortController();
    abort.current = ac;
    const id = character.slice(character.indexOf(':') + 1);
    const t0 = performance.now();
    try {
      const out = await exportTake(
        take,
        format,
        { characterId: id, background: background === 'transparent' ? 'transparent' : colour, bindings },
        { onProgress: setProgress, signal: ac.signal },
      );
      setResult({ url: URL.createObjectURL(out.blob), fileName: out.fileName, sizeBytes: out.blob.size, seconds: (performance.now() - t0) / 1000, notes: out.notes });
    } catch (err) {
      if (!ac.signal.aborted) setError(err instanceof Error ? err.message : String(err));
    } finally {
      setProgress(null);
      abort.current = null;
    }
  };

  return (
    <div className="take-export" data-testid="take-export">
      <select value={format} onChange={(e) => setFormat(e.target.value as ExportFormat)} data-testid="export-format" aria-label="Export format">
        {EXPORT_FORMATS.map((f) => (
          <option key={f} value={f}>{FORMAT_LABELS[f]}</option>
        ))}
      </select>
      {NEEDS_CHARACTER.includes(format) && (
        <select value={character} onChange={(e) => setCharacter(e.target.value)} data-testid="export-character" aria-label="Character to render">
          {!characterExists(take.character) && <option value={`${take.character.kind}:${take.character.id}`}>{take.character.id} (missing)</option>}
          {characters
            .filter((c) => format !== 'glb' || hasGlbWriter(`${c.kind}:${c.id}`))
            .map((c) => (
              <option key={`${c.kind}:${c.id}`} value={`${c.kind}:${c.id}`}>{c.displayName}</option>
            ))}
        </select>
      )}
      {(format === 'webm' || format === 'png-zip') && (
        <>
          <select value={background} onChange={(e) => setBackground(e.target.value as 'transparent' | 'colour')} data-testid="export-background" aria-label="Background">
            <option value="transparent">transparent</option>
            <option value="colour">colour</option>
          </select>
          {background === 'colour' && <input type="color" value={colour} onChange={(e) => setColour(e.target.value)} aria-label="Background colour" />}
        </>
      )}
      {progress === null ? (
        <button onClick={() => void run()} data-testid="export-run">Export</button>
      ) : (
        <span className="job">
          <progress value={progress} max={1} data-testid="export-progress" /> {Math.round(progress * 100)} %
          <button onClick={() => abort.current?.abort()} data-testid="export-cancel">Cancel</button>
        </span>
      )}
      {result && (
        <a href={result.url} download={result.fileName} className="button" data-testid="export-download" data-size={result.sizeBytes}>
          Download {result.fileName} ({(result.sizeBytes / 1e6).toFixed(2)} MB, {result.seconds.toFixed(1)} s)
        </a>
      )}
      {result?.notes.map((n) => <div key={n} className="muted">{n}</div>)}
      {error && <div className="expr-message error" data-testid="export-error">{error}</div>}
    </div>
  );
}
