// CLUCalc's mouse modes 1 to 9 (CLUDrawBase::Mouse): with one chosen, a drag no longer turns the camera but that
// mode's values, which the script reads: the left button turns its rotation angles (x: about axis 1, y: axis 3,
// with Shift axis 2; 2 degrees a pixel), the right button moves its translation (x: axis 1, y: axis 3, with Shift
// axis 2 upwards; 0.05 a pixel). `mouse` holds them as CLUCalc does: mode -> {rotation: [degrees], translation}.

// the script uses the mouse's values (the toolbar's "mouse" menu is shown then)
export const MOUSE_USE = /\b(Mouse|GetMouseValue)\s*\(/;

// a drag of (dx, dy) pixels with the button (0 left, else right) in that mode
export function mouseDragged(mouse, mode, button, dx, dy, shift = false) {
  const values = (mouse[mode] ??= { rotation: [0, 0, 0], translation: [0, 0, 0] });
  if (button === 0) {
    values.rotation[0] = (values.rotation[0] + 2 * dx) % 360;
    values.rotation[shift ? 1 : 2] = (values.rotation[shift ? 1 : 2] + 2 * dy) % 360;
  } else {
    values.translation[0] += 0.05 * dx;
    if (shift) values.translation[1] -= 0.05 * dy;
    else values.translation[2] += 0.05 * dy;
  }
}

// the values as a run takes them: the angles in radians
export function mouseValues(mouse) {
  return Object.fromEntries(Object.entries(mouse).map(([mode, { rotation, translation }]) =>
    [mode, { rotation: rotation.map((d) => (d * Math.PI) / 180), translation }]));
}
