// The host page of the viewer check: what Foxglove Studio's own web entry point does, with
// two services replaced so that a run is repeatable. The layout storage holds one layout,
// the record's (data/layout.json beside the page), selected through the user profile the app reads at start;
// the app configuration lives in memory, so nothing leaks between runs.
(async () => {
  const h = React.createElement;

  class MemoryAppConfiguration {
    constructor(values) {
      this.values = new Map(Object.entries(values));
      this.listeners = new Map();
    }
    get(key) {
      return this.values.get(key);
    }
    async set(key, value) {
      this.values.set(key, value);
      for (const cb of this.listeners.get(key) ?? []) cb(value);
    }
    addChangeListener(key, cb) {
      if (!this.listeners.has(key)) this.listeners.set(key, new Set());
      this.listeners.get(key).add(cb);
    }
    removeChangeListener(key, cb) {
      this.listeners.get(key)?.delete(cb);
    }
  }

  class OneLayoutStorage {
    constructor(layout) {
      this.layouts = new Map([[layout.id, layout]]);
    }
    async list() {
      return [...this.layouts.values()];
    }
    async get(_namespace, id) {
      return this.layouts.get(id);
    }
    async put(_namespace, layout) {
      this.layouts.set(layout.id, layout);
      return layout;
    }
    async delete(_namespace, id) {
      this.layouts.delete(id);
    }
    async importLayouts() {}
    async migrateUnnamespacedLayouts() {}
  }

  const data = await (await fetch("data/layout.json")).json();
  const layout = {
    id: "stickslip",
    name: "stickslip",
    permission: "CREATOR_WRITE",
    baseline: { data, savedAt: new Date(0).toISOString() },
    working: undefined,
    syncInfo: undefined,
  };
  localStorage.setItem("studio.profile-data", JSON.stringify({ currentLayoutId: "stickslip" }));

  await self.initI18n();
  const appConfiguration = new MemoryAppConfiguration({
    colorScheme: "light",
    "telemetry.telemetryEnabled": false,
    "telemetry.crashReportingEnabled": false,
  });
  ReactDOM.render(
    h(self.App, {
      deepLinks: [window.location.href],
      appConfiguration,
      dataSources: [new self.RemoteDataSourceFactory()],
      layoutStorage: new OneLayoutStorage(layout),
      extensionLoaders: [],
      enableGlobalCss: true,
    }),
    document.getElementById("root"),
  );
})().catch((error) => {
  console.error("host page failed:", error);
});
