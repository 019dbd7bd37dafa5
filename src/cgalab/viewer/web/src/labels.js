// The names and texts drawn over the 3D view as HTML: each anchored entry's name at its point, and the text
// entries (DrawText, DrawLatex: {text, at, align, scale, color, overlay, latex}) at theirs, or on the screen (0 ..
// 100, y down) where drawn in an overlay. `project` maps a world point to the view's pixels ({x, y, visible}).
export function labelElements(anchors, texts, project, width, height) {
  const names = anchors.map(({ name, anchor }) => {
    const span = document.createElement("span");
    const at = project(anchor.x, anchor.y, anchor.z);
    span.textContent = name;
    span.style.left = `${at.x}px`;
    span.style.top = `${at.y}px`;
    span.style.display = at.visible ? "" : "none";
    return span;
  });
  // `align` is the point of the text's box at its position (0 .. 1, x right, y up)
  const written = texts.map(({ text, at, align, scale, color, overlay: onScreen, latex }) => {
    const span = document.createElement("span");
    span.className = latex ? "text latex" : "text";
    span.textContent = text;
    const where = onScreen ? { x: (at.x / 100) * width, y: (at.y / 100) * height, visible: true }
      : project(at.x, at.y, at.z);
    span.style.left = `${where.x}px`;
    span.style.top = `${where.y}px`;
    span.style.transform = `translate(${-100 * align[0]}%, ${-100 * (1 - align[1])}%)`;
    span.style.fontSize = `${Math.max(8, Math.min(40, 14 * scale))}px`;  // pixels, not the scene's units
    span.style.color = `rgba(${color.slice(0, 3).map((c) => Math.round(255 * c)).join(",")},${color[3]})`;
    span.style.display = where.visible ? "" : "none";
    return span;
  });
  return [...names, ...written];
}
