// Independent KTX2 reader for the dermis tests: parses a file with ktx-parse (not dermis's code)
// and prints, as JSON on stdout, the header, the data format descriptor, the key/value data, the
// level sizes and level 0's texel values decoded from the raw bytes.
// Usage: node read_ktx2.mjs FILE.ktx2
import { readFileSync } from "node:fs";
import { read, write } from "ktx-parse";

const VK_FORMAT_R16G16B16A16_SFLOAT = 97;
const VK_FORMAT_R32G32B32A32_SFLOAT = 109;

// IEEE 754 binary16 to a JS number: sign, 5-bit exponent (bias 15), 10-bit fraction.
function halfToNumber(bits) {
  const sign = bits & 0x8000 ? -1 : 1;
  const exponent = (bits >> 10) & 0x1f;
  const fraction = bits & 0x3ff;
  if (exponent === 0) return sign * fraction * 2 ** -24;
  if (exponent === 31) return fraction ? NaN : sign * Infinity;
  return sign * (1 + fraction / 1024) * 2 ** (exponent - 15);
}

function texels(container) {
  const bytes = container.levels[0].levelData;
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const values = [];
  if (container.vkFormat === VK_FORMAT_R16G16B16A16_SFLOAT) {
    for (let offset = 0; offset < bytes.byteLength; offset += 2) {
      values.push(halfToNumber(view.getUint16(offset, true)));
    }
  } else if (container.vkFormat === VK_FORMAT_R32G32B32A32_SFLOAT) {
    for (let offset = 0; offset < bytes.byteLength; offset += 4) {
      values.push(view.getFloat32(offset, true));
    }
  }
  return values;
}

const path = process.argv[2];
const data = new Uint8Array(readFileSync(path));
const container = read(data);
const keyValue = {};
for (const [key, value] of Object.entries(container.keyValue)) {
  keyValue[key] = typeof value === "string" ? value : Array.from(value);
}
// Serialising the parsed container again with ktx-parse's own writer must give the same bytes
// if dermis laid the file out (offsets, padding, alignment) the way the specification does.
const rewritten = write(container, { keepWriter: true });
const identical = rewritten.length === data.length && rewritten.every((byte, i) => byte === data[i]);

console.log(
  JSON.stringify({
    vkFormat: container.vkFormat,
    typeSize: container.typeSize,
    pixelWidth: container.pixelWidth,
    pixelHeight: container.pixelHeight,
    pixelDepth: container.pixelDepth,
    layerCount: container.layerCount,
    faceCount: container.faceCount,
    levelCount: container.levelCount,
    supercompressionScheme: container.supercompressionScheme,
    levels: container.levels.map((level) => ({
      byteLength: level.levelData.byteLength,
      uncompressedByteLength: level.uncompressedByteLength,
    })),
    dataFormatDescriptor: container.dataFormatDescriptor,
    keyValue,
    rewrittenIdentical: identical,
    texels: texels(container),
  }),
);
