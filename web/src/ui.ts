// Small DOM helpers: elements by test id, downloads, the toast.

export function byTestId<T extends HTMLElement = HTMLElement>(id: string, root: ParentNode = document): T {
  const el = root.querySelector<T>(`[data-testid="${id}"]`);
  if (!el) throw new Error(`the page has no element data-testid="${id}"`);
  return el;
}

/** Saves a blob as a file through a temporary link. */
export function download(blob: Blob, filename: string): void {
  const url = URL.createObjectURL(blob);
  const a = document.createElement("a");
  a.href = url;
  a.download = filename;
  a.style.display = "none";
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

let toastTimer = 0;
/** A short message at the bottom of the page. */
export function toast(message: string, kind: "info" | "error" = "info", ms = 3500): void {
  const el = byTestId("toast");
  el.textContent = message;
  el.classList.toggle("error", kind === "error");
  el.hidden = false;
  clearTimeout(toastTimer);
  toastTimer = window.setTimeout(() => (el.hidden = true), ms);
}

/** Reads a file chosen in an <input type=file> as text or a data URL. */
export function readFile(file: File, as: "text" | "dataURL"): Promise<string> {
  return new Promise((resolve, reject) => {
    const reader = new FileReader();
    reader.onload = () => resolve(String(reader.result));
    reader.onerror = () => reject(reader.error ?? new Error(`cannot read ${file.name}`));
    if (as === "text") reader.readAsText(file);
    else reader.readAsDataURL(file);
  });
}

/** Is the event's target a text field (where shortcuts must not fire). */
export function typingInto(target: EventTarget | null): boolean {
  const el = target as HTMLElement | null;
  if (!el) return false;
  if (el.isContentEditable) return true;
  if (el.tagName === "TEXTAREA" || el.tagName === "SELECT") return true;
  if (el.tagName === "INPUT") {
    const type = (el as HTMLInputElement).type;
    return !["checkbox", "radio", "button", "range", "file"].includes(type);
  }
  return false;
}

/**
 * A photo too large to send, as a JPEG of at most `maxBytes`: drawn upright
 * (by its EXIF orientation) at most 2400 px on its longer side, smaller if
 * need be. Tracing works at 1600 px, so nothing it reads is lost.
 */
export async function shrinkImage(file: Blob, maxBytes: number): Promise<Blob> {
  const bitmap = await createImageBitmap(file, { imageOrientation: "from-image" });
  try {
    let scale = Math.min(1, 2400 / Math.max(bitmap.width, bitmap.height));
    for (;;) {
      const width = Math.max(1, Math.round(bitmap.width * scale));
      const height = Math.max(1, Math.round(bitmap.height * scale));
      const canvas = new OffscreenCanvas(width, height);
      const ctx = canvas.getContext("2d");
      if (!ctx) throw new Error("the browser gave no 2D canvas");
      ctx.fillStyle = "#fff"; // a transparent PNG's background is paper, not black
      ctx.fillRect(0, 0, width, height);
      ctx.drawImage(bitmap, 0, 0, width, height);
      const jpeg = await canvas.convertToBlob({ type: "image/jpeg", quality: 0.9 });
      if (jpeg.size <= maxBytes) return jpeg;
      if (Math.max(width, height) < 800) {
        throw new Error(`the image is too large to send (the server takes ${Math.round(maxBytes / 1024)} KB)`);
      }
      scale *= 0.7;
    }
  } finally {
    bitmap.close();
  }
}
