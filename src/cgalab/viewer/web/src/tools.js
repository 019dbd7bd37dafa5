// The script's tools as controls (cgalab.clu.widgets.Widget): a slider, a number box (Input, Stepper), a check
// box, a button, a choice (its entries, the value their index from 1) or a text box. Their values live in
// `values` (the page's hook.tools, sent with every run); a change calls changed(name) (the page runs the script
// with EM_TOOL and the tool's name as ToolName). The controls are rebuilt only when the tools themselves change
// (kinds, names, ranges, entries), not their values.
import GUI from "lil-gui";

export function createTools(container, values, changed) {
  const gui = new GUI({ container, title: "tools" });
  gui.domElement.style.display = "none";
  const shown = {};  // what the controls show: the tools' values, a check box's as a boolean
  const asShown = (widget, value) => (widget.kind === "checkbox" ? !!value : value);
  let key = "";

  function add(widget) {
    const { kind, name } = widget;
    const onChange = (value) => {
      if (kind !== "button") values[name] = kind === "checkbox" ? (value ? 1 : 0) : value;
      changed(name);
    };
    let controller;
    if (kind === "button") {
      controller = gui.add({ [name]: onChange }, name);
    } else if (kind === "choice") {
      controller = gui.add(shown, name, Object.fromEntries(widget.options.map((label, k) => [label, k + 1])));
    } else if (kind === "checkbox" || kind === "text") {
      controller = gui.add(shown, name);
    } else {
      const ranged = kind === "slider" && widget.minimum !== null && widget.maximum !== null;
      controller = ranged ? gui.add(shown, name, widget.minimum, widget.maximum, widget.step || undefined)
        : gui.add(shown, name);
      if (!ranged && widget.step) controller.step(widget.step);
      if (!ranged && widget.minimum !== null) controller.min(widget.minimum);
      if (!ranged && widget.maximum !== null) controller.max(widget.maximum);
    }
    if (kind === "text") controller.onFinishChange(onChange);
    else if (kind !== "button") controller.onChange(onChange);
    if (widget.tooltip) controller.domElement.title = widget.tooltip;
    controller.domElement.dataset.tool = name;
    return controller;
  }

  // the tools of a run: their values as the run read them (clamped to their ranges), the controls rebuilt if new
  function update(widgets) {
    gui.domElement.style.display = widgets.length ? "" : "none";
    const names = new Set(widgets.map((w) => w.name));
    for (const name of Object.keys(values)) if (!names.has(name)) delete values[name];  // an edit removed it
    for (const widget of widgets) {
      if (widget.kind === "button") continue;
      values[widget.name] = widget.value;
      shown[widget.name] = asShown(widget, widget.value);
    }
    const now = JSON.stringify(widgets.map(({ kind, name, minimum, maximum, step, options }) => [kind, name, minimum, maximum, step, options]));
    if (now !== key) {
      key = now;
      gui.controllersRecursive().forEach((controller) => controller.destroy());
      for (const widget of widgets) add(widget);
    }
    gui.controllersRecursive().forEach((controller) => controller.updateDisplay());
  }

  return { update };
}
