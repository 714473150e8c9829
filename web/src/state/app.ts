/**
 * The app's named state: the current ViewState (mirrored into the URL), the server's
 * variant catalogue, notices for the user, and the busy counter.
 */
import type { VariantsInfo } from "../api/types";
import { atom } from "./store";
import { decode, emptyState, encode, type DecodeOptions, type ViewState } from "./permalink";
import { PANEL_IDS } from "../plots/catalog";

export const view = atom<ViewState>(emptyState());
export const variantsInfo = atom<VariantsInfo | null>(null);
export const notices = atom<string[]>([]);
export const busy = atom<number>(0);

export function notify(...msgs: string[]): void {
  if (msgs.length) notices.set([...notices.get(), ...msgs]);
}

export function decodeOptions(): DecodeOptions {
  const info = variantsInfo.get();
  return {
    presets: info?.presets.map((p) => p.name),
    schema: info?.param_schema,
    // Each entry's own schema (peers have theirs); servers before peers: the DCM's for all.
    schemaFor: (preset) => info?.presets.find((p) => p.name === preset)?.param_schema ?? info?.param_schema,
    panelIds: PANEL_IDS,
  };
}

/** The URL for a state: the current path (/ or /s/{slug}) plus the encoded hash. */
export function urlFor(state: ViewState, path = location.pathname): string {
  return state.log_id ? `${path}#${encode(state)}` : path;
}

/**
 * Change the view. `push` adds a history entry (discrete actions: open a log, add a variant);
 * otherwise the current entry is replaced (zoom, pan, cursor), so back/forward walk actions.
 */
let pendingReplace: number | undefined;

export function commit(next: ViewState, opts: { push?: boolean; path?: string } = {}): void {
  const url = urlFor(next, opts.path ?? location.pathname);
  window.clearTimeout(pendingReplace);
  if (opts.push) {
    if (url !== location.pathname + location.hash) history.pushState(null, "", url);
  } else {
    // Zoom/pan/cursor change many times a second: write the URL once things settle
    // (browsers throttle history calls), the view itself updates at once.
    pendingReplace = window.setTimeout(() => {
      if (view.get() !== next) return; // navigated elsewhere (library, back/forward) meanwhile
      if (url !== location.pathname + location.hash) history.replaceState(null, "", url);
    }, 150);
  }
  view.set(next);
}

export function stateFromHash(): { state: ViewState; notices: string[] } {
  return decode(location.hash, decodeOptions());
}

export function withBusy<T>(p: Promise<T>): Promise<T> {
  busy.update((n) => n + 1);
  return p.finally(() => busy.update((n) => n - 1));
}
