/**
 * After training: the cross-validated confusion matrix as a heat map (rows = performed, columns =
 * recognised) and, for each weak expression, what it is mistaken for and a one-click retake.
 */
import { coach, type Confusion } from '../expressions/coaching';

export function CoachingView(props: { confusion: Confusion; onRetake: (label: string) => void }) {
  const { confusion, onRetake } = props;
  const advice = coach(confusion);
  const weak = advice.filter((a) => a.weak);
  return (
    <div className="coaching" data-testid="coaching">
      <table className="confusion" aria-label="Cross-validated confusion: rows performed, columns recognised">
        <thead>
          <tr>
            <th title="performed ↓ / recognised →">↓ / →</th>
            {confusion.labels.map((l) => <th key={l} title={l}>{l.slice(0, 6)}</th>)}
          </tr>
        </thead>
        <tbody>
          {confusion.labels.map((l, i) => {
            const row = confusion.counts[i];
            const total = row.reduce((a, b) => a + b, 0) || 1;
            return (
              <tr key={l}>
                <th title={l}>{l.slice(0, 10)}</th>
                {row.map((v, j) => {
                  const share = v / total;
                  const colour = i === j ? `rgba(80, 200, 120, ${share})` : `rgba(240, 90, 80, ${Math.min(1, share * 1.5)})`;
                  return <td key={j} style={{ background: colour }} title={`${l} recognised as ${confusion.labels[j]}: ${v} frames`}>{Math.round(share * 100)}</td>;
                })}
              </tr>
            );
          })}
        </tbody>
      </table>
      {weak.length === 0 ? (
        <p className="ok" data-testid="coaching-ok">Every expression is recognised reliably in cross-validation.</p>
      ) : (
        <ul className="advice">
          {weak.map((a) => (
            <li key={a.label} data-testid={`advice-${a.label}`}>
              <strong>{a.label}</strong>: {a.message}{' '}
              <button onClick={() => onRetake(a.label)}>Retake</button>
            </li>
          ))}
        </ul>
      )}
    </div>
  );
}
