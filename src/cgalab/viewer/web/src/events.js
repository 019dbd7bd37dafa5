// CLUCalc's events as the page sends them (cgalab.clu.events): ExecMode's flags and the queue of events still to
// run, in order. An event joins the last one waiting where neither is a key's (an edit and a tool change while a
// run is on its way make one run with both flags, ToolName the last named); a key's down and up stay apart and in
// order, as a script tells them apart (if EM_KEYDOWN ... else if EM_KEYUP).

// CLUCalc's ExecMode flags (CLUCodeBase.h, as cgalab.clu.events has them)
export const EM = { NEW: 0x1, CHANGE: 0x2, ANIMATE: 0x4, USER: 0x8, TOOL: 0x10, KEYDOWN: 0x40, KEYUP: 0x80 };

const KEYS = EM.KEYDOWN | EM.KEYUP;
const MAX_PENDING = 64;

// The queue starts with the page's first run (EM_NEW | EM_CHANGE).
export function createEvents() {
  const pending = [{ exec_mode: EM.NEW | EM.CHANGE, tool_name: "" }];
  let lastRunTime = 0;
  return {
    get waiting() { return pending.length; },
    happened(mode, toolName = "") {
      const last = pending[pending.length - 1];
      if (last && !((last.exec_mode | mode) & KEYS)) {
        last.exec_mode |= mode;
        last.tool_name = toolName || last.tool_name;
      } else {
        pending.push({ exec_mode: mode, tool_name: toolName });
        if (pending.length > MAX_PENDING) pending.splice(1, 1);  // the page fell behind: drop the oldest but one
      }
    },
    // the next event to run, with dTime: the time since the last animation frame's run (0 for the others)
    take(time) {
      const event = pending.shift();
      const dtime = event.exec_mode & EM.ANIMATE ? Math.max(time - lastRunTime, 0) : 0;
      if (event.exec_mode & EM.ANIMATE) lastRunTime = time;
      return { ...event, dtime };
    },
  };
}
