// The chunk decompressors @mcap/core takes (decompressHandlers), keyed by the chunk's compression
// field as the MCAP specification names them: "zstd" (a zstd frame, fzstd) and "lz4" (an LZ4
// frame, lz4js). Each gets the chunk's records and their uncompressed size (bigint).
import { decompress as zstdDecompress } from "fzstd";
import lz4 from "lz4js";

export const decompressHandlers = {
  zstd: (buffer, decompressedSize) => zstdDecompress(buffer, new Uint8Array(Number(decompressedSize))),
  lz4: (buffer, decompressedSize) => Uint8Array.from(lz4.decompress(buffer, Number(decompressedSize))),
};
