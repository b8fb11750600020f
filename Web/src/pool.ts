// A small pool of decoding workers with a queue; a generation number lets the page drop the
// work of an entry it no longer wants (the user moved the time slider on).

import type { WorkerReply, WorkerRequest } from "./protocol";

type Request = WorkerRequest extends infer R ? (R extends unknown ? Omit<R, "id"> : never) : never;

type Task = {
  req: WorkerRequest;
  transfer: Transferable[];
  resolve: (r: WorkerReply) => void;
  reject: (e: Error) => void;
  gen: number;
  onProgress?: (done: number) => void;
};

export class Cancelled extends Error {
  constructor() {
    super("cancelled");
  }
}

export class WorkerPool {
  private workers: Worker[] = [];
  private busy: (Task | null)[] = [];
  private queue: Task[] = [];
  private nextId = 1;

  constructor(url: string, size: number) {
    for (let i = 0; i < size; i++) {
      const w = new Worker(url);
      w.onmessage = (ev: MessageEvent) => this.reply(i, ev.data as WorkerReply);
      w.onerror = (ev) => {
        const t = this.busy[i];
        this.busy[i] = null;
        if (t) t.reject(new Error(`the decoding worker failed: ${ev.message || "unknown error"}`));
        this.pump();
      };
      this.workers.push(w);
      this.busy.push(null);
    }
  }

  /** How many workers run at once. */
  get size(): number {
    return this.workers.length;
  }

  run(req: Request, gen: number, transfer: Transferable[] = [],
    onProgress?: (done: number) => void): Promise<WorkerReply> {
    return new Promise((resolve, reject) => {
      const full = { ...req, id: this.nextId++ } as WorkerRequest;
      this.queue.push({ req: full, transfer, resolve, reject, gen, onProgress });
      this.pump();
    });
  }

  /** Drop every queued task of generations other than ``keep`` and abort their downloads. */
  cancelOthers(keep: number): void {
    // the depth-order computations are never dropped: their entry keeps its planes in them
    const drop = (t: Task) => t.gen !== keep && t.req.type !== "order";
    const dropped = this.queue.filter(drop);
    this.queue = this.queue.filter((t) => !drop(t));
    for (const t of dropped) t.reject(new Cancelled());
    this.busy.forEach((t, i) => {
      if (t && t.gen !== keep && t.req.type !== "order") this.workers[i].postMessage({ type: "cancel", id: t.req.id });
    });
  }

  /** Drop the queued tasks of generation ``gen`` and abort its downloads. */
  cancel(gen: number): void {
    const dropped = this.queue.filter((t) => t.gen === gen);
    this.queue = this.queue.filter((t) => t.gen !== gen);
    for (const t of dropped) t.reject(new Cancelled());
    this.busy.forEach((t, i) => {
      if (t && t.gen === gen && t.req.type !== "order") this.workers[i].postMessage({ type: "cancel", id: t.req.id });
    });
  }

  private pump(): void {
    for (let i = 0; i < this.workers.length && this.queue.length; i++) {
      if (this.busy[i]) continue;
      const t = this.queue.shift()!;
      this.busy[i] = t;
      this.workers[i].postMessage(t.req, t.transfer);
    }
  }

  private reply(i: number, r: WorkerReply): void {
    const t = this.busy[i];
    if (!t) return;
    if (r.type === "progress") {
      t.onProgress?.((r as { done: number }).done);
      return;
    }
    this.busy[i] = null;
    if ((r as { ok: boolean }).ok) t.resolve(r);
    else if ((r as { error: string }).error === "cancelled") t.reject(new Cancelled());
    else t.reject(new Error((r as { error: string }).error));
    this.pump();
  }
}
