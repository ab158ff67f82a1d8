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

/**
 * Topic -> { schema, count } from the summary, the config from the metadata, the point
 * messages (id -> message), and how many points each class id has.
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
    for await (const meta of reader.readMetadata({ name: "stickslip" })) {
      config = JSON.parse(meta.metadata.get("config"));
    }
    const points = new Map();
    const classes = new Map();
    const decoder = new TextDecoder();
    for await (const message of reader.readMessages({ topics: ["/stickslip/point"] })) {
      const body = JSON.parse(decoder.decode(message.data));
      points.set(body.point, body);
      classes.set(body.class_id, (classes.get(body.class_id) ?? 0) + 1);
    }
    return { topics, config, points, classes };
  } finally {
    await handle.close();
  }
}
