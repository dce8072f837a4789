/** One page of a class's entries: a thumbnail per entry, its label source, selection by click. */
import { useEffect, useRef, type MouseEvent } from 'react';
import type { DatabaseEntryPlan } from '../../characters/database/plan';
import type { LabelSource } from '../../rig/retargetPack';
import { THUMB_PX } from './thumbnails';

export interface TileInfo {
  readonly entry: number;
  readonly source: LabelSource;
  readonly label: string;
  readonly plan: DatabaseEntryPlan;
  readonly thumb: ImageBitmap | undefined;
}

const SOURCE_TITLE: Record<LabelSource, string> = {
  construction: 'a key pose: its expression holds by construction',
  network: "the character network's reading: check it",
  user: 'your relabel',
};

function Tile({ info, selected, onClick }: { info: TileInfo; selected: boolean; onClick: (entry: number, e: MouseEvent) => void }) {
  const canvas = useRef<HTMLCanvasElement>(null);
  useEffect(() => {
    const c = canvas.current;
    if (!c || !info.thumb) return;
    try {
      c.getContext('2d')?.drawImage(info.thumb, 0, 0, c.width, c.height);
    } catch {
      // A bitmap closed by the cache (or the grid closing) leaves the tile blank; nothing to report.
    }
  }, [info.thumb]);
  const { plan } = info;
  const kind = plan.kind === 'key' ? `key ${plan.expression}${plan.intensity ? ` ${Math.round(plan.intensity * 100)}%` : ''}` : 'random';
  return (
    <button
      className="review-tile"
      data-testid="review-tile"
      data-entry={info.entry}
      data-label={info.label}
      data-source={info.source}
      data-rendered={info.thumb ? 'yes' : 'no'}
      aria-pressed={selected}
      title={`entry ${info.entry} (${kind}): ${info.label}, ${SOURCE_TITLE[info.source]}`}
      onClick={(e) => onClick(info.entry, e)}
    >
      <canvas ref={canvas} width={THUMB_PX} height={THUMB_PX} />
      <span className="review-caption">
        <span>#{info.entry}</span>
        <span className={`review-badge review-badge-${info.source}`} data-testid="review-badge">{info.source}</span>
      </span>
    </button>
  );
}

interface Props {
  tiles: readonly TileInfo[];
  selected: ReadonlySet<number>;
  onClick: (entry: number, e: MouseEvent) => void;
  empty: string;
}

export function ReviewTiles({ tiles, selected, onClick, empty }: Props) {
  return (
    <div className="review-tiles" data-testid="review-tiles">
      {tiles.length === 0 && <div className="review-empty">{empty}</div>}
      {tiles.map((t) => <Tile key={t.entry} info={t} selected={selected.has(t.entry)} onClick={onClick} />)}
    </div>
  );
}
