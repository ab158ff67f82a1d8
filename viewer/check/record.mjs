// What the viewer should show, read from the record with the official MCAP reader
// (@mcap/core), so the check asserts against the file and not against numbers copied here.
import { open } from "node:fs/promises";
import { McapIndexedReader } from "@mcap/core";
import { decompress } from "fzstd";

class FileReadable {
  constructor(handle, size) {
    this.handle = handle;
    this.bytes = size;
  }
  async size() {
    return BigInt(this.bytes);
  }
  async read(offset, size) {
    const buffer = new Uint8Array(Number(size));
    await this.handle.read(buffer, 0, buffer.length, Number(offset));
    return buffer;
  }
}

/** How many cells of a foxglove.Grid message hold each value of its first float32 field. */
function gridCounts(grid) {
  const bytes = Buffer.from(grid.data, "base64");
  const counts = new Map();
  for (let at = 0; at + 4 <= bytes.length; at += grid.cell_stride) {
    const v = bytes.readFloatLE(at);
    counts.set(v, (counts.get(v) ?? 0) + 1);
  }
  return counts;
}

/**
 * Topic -> { schema, count } from the summary, the kind (`map` for a map) and config from
 * the metadata, the first message of each topic at log time 0 or at the record's start
 * (what a viewer shows on opening), the point messages of a map (id -> message), and how
 * many cells of the first grid (the map's, or the first basin's) hold each value.
 */
export async function readRecord(path) {
  const handle = await open(path, "r");
  try {
    const { size } = await handle.stat();
    const reader = await McapIndexedReader.Initialize({
      readable: new FileReadable(handle, size),
      decompressHandlers: {
        zstd: (data, decompressedSize) => decompress(data, new Uint8Array(Number(decompressedSize))),
      },
    });
    const topics = new Map();
    for (const [id, channel] of reader.channelsById) {
      const count = reader.statistics?.channelMessageCounts.get(id) ?? 0n;
      topics.set(channel.topic, {
        schema: reader.schemasById.get(channel.schemaId)?.name ?? "",
        count: Number(count),
      });
    }
    let config;
    let kind = "map";
    for await (const meta of reader.readMetadata({ name: "stickslip" })) {
      config = JSON.parse(meta.metadata.get("config"));
      kind = meta.metadata.get("kind") ?? "map";
    }
    const decoder = new TextDecoder();
    const points = new Map();
    const first = new Map();
    const small = [...topics].filter(([t, { count }]) => count <= 1000 || t === "/stickslip/point").map(([t]) => t);
    for await (const message of reader.readMessages({ topics: small })) {
      const topic = reader.channelsById.get(message.channelId).topic;
      const body = JSON.parse(decoder.decode(message.data));
      if (!first.has(topic)) first.set(topic, body);
      if (topic === "/stickslip/point") points.set(body.point, body);
    }
    const grid = first.get("/stickslip/map") ?? first.get("/stickslip/basin");
    return { topics, kind, config, points, first, cells: grid ? gridCounts(grid) : new Map() };
  } finally {
    await handle.close();
  }
}
