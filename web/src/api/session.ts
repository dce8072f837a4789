/**
 * The API answers only requests that carry this launch's session cookie (server/access.py), which
 * loading one of Mimic's pages sets. When the server was restarted after this page loaded, the
 * cookie is the old launch's and the API says so (403, `X-Mimic-Session: expired`): then a page is
 * fetched once to get the new launch's cookie, and the request is sent again. Nothing was done by
 * the refused request, so sending it again is safe.
 */

export const SESSION_HEADER = 'x-mimic-session';

let renewing: Promise<void> | null = null;

/** Fetch Mimic's start page for its Set-Cookie; concurrent callers share one fetch. */
function renewSession(): Promise<void> {
  renewing ??= fetch('/', { cache: 'no-store', credentials: 'same-origin' })
    .then(
      (res) => void res.body?.cancel(),
      () => undefined, // unreachable: the retried request will say so
    )
    .finally(() => {
      renewing = null;
    });
  return renewing;
}

/** fetch() for /api URLs, renewing the session once if the server restarted since the page loaded. */
export async function apiFetch(url: string, init?: RequestInit): Promise<Response> {
  const res = await fetch(url, init);
  if (res.status !== 403 || res.headers.get(SESSION_HEADER) !== 'expired') return res;
  await res.body?.cancel();
  await renewSession();
  return fetch(url, init);
}
