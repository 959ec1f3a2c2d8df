// Builds the page into MANNEQUIN_WEB_OUT (or `vite build --outDir DIR`),
// bundling the WebAssembly kinematics that scripts/build-web.sh copies into
// src/wasm/ (from MANNEQUIN_WASM_DIR, default ../build/wasm, when src/wasm
// is absent, e.g. under `npm run dev`). The dev server forwards /api to a
// running `mannequin serve` (MANNEQUIN_API, default http://127.0.0.1:8080).
import { existsSync } from "node:fs";
import { fileURLToPath } from "node:url";
import path from "node:path";
import { defineConfig } from "vite";

const here = path.dirname(fileURLToPath(import.meta.url));
const copied = path.join(here, "src/wasm");
const wasmDir = existsSync(path.join(copied, "mannequin_kinematics.mjs"))
  ? copied
  : path.resolve(here, process.env.MANNEQUIN_WASM_DIR ?? "../build/wasm");

export default defineConfig({
  root: here,
  base: "./",
  resolve: {
    alias: { "mannequin-kinematics": path.join(wasmDir, "mannequin_kinematics.mjs") },
  },
  build: {
    outDir: process.env.MANNEQUIN_WEB_OUT ?? path.resolve(here, "dist"),
    emptyOutDir: true,
    target: "es2022",
    chunkSizeWarningLimit: 1500,
    assetsInlineLimit: 0,
  },
  server: {
    fs: { allow: [here, wasmDir] },
    proxy: { "/api": process.env.MANNEQUIN_API ?? "http://127.0.0.1:8080" },
  },
});
