/** A tiny observable value ("atom", as in speedscope's app-state): get, set, subscribe. */
export interface Atom<T> {
  get(): T;
  set(value: T): void;
  update(fn: (value: T) => T): void;
  subscribe(fn: (value: T, previous: T) => void): () => void;
}

export function atom<T>(initial: T): Atom<T> {
  let value = initial;
  let listeners: ((value: T, previous: T) => void)[] = [];
  return {
    get: () => value,
    set(next: T) {
      if (Object.is(next, value)) return;
      const previous = value;
      value = next;
      for (const fn of [...listeners]) fn(value, previous);
    },
    update(fn) { this.set(fn(value)); },
    subscribe(fn) {
      listeners.push(fn);
      return () => { listeners = listeners.filter((f) => f !== fn); };
    },
  };
}
