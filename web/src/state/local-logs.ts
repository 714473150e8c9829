/**
 * The user's own uploads, kept in localStorage by id (uploads are private by default, so the
 * server does not list them). The delete token stays with them.
 */
export interface OwnLog {
  id: string;
  name: string;
  delete_token: string | null;
  added_at: string;
}

const KEY = "dizzy.ownLogs.v1";

export function ownLogs(): OwnLog[] {
  try {
    const raw: unknown = JSON.parse(localStorage.getItem(KEY) ?? "[]");
    if (!Array.isArray(raw)) return [];
    return raw.filter((x): x is OwnLog => !!x && typeof x === "object" && typeof (x as OwnLog).id === "string");
  } catch {
    return [];
  }
}

function save(list: OwnLog[]): void {
  try {
    localStorage.setItem(KEY, JSON.stringify(list));
  } catch (err) {
    console.warn("could not save the upload list", err);
  }
}

export function addOwnLog(log: OwnLog): void {
  save([log, ...ownLogs().filter((x) => x.id !== log.id)]);
}

export function removeOwnLog(id: string): void {
  save(ownLogs().filter((x) => x.id !== id));
}
