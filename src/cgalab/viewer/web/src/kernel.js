// A script's compiled scene (POST /api/kernel: the compiler's JavaScript of its scene, cgalab.clu.compile), which
// the page evaluates itself on animation frames and slider moves. A kernel belongs to one source text.

// the kernel of the server's answer for that source text, its scene's entries those of the run (`base`)
export function loadKernel(answer, source, base) {
  const fn = new Function(`${answer.kernel.js}\nreturn ${answer.kernel.name};`)();
  return { source, fn, inputs: answer.kernel.inputs, layout: answer.kernel.layout, base };
}

// the scene at that time and those inputs (a free variable not given is 1): the run's entries, their drawn
// parameters the kernel's
export function kernelScene(kernel, time, inputs) {
  const out = kernel.fn(...kernel.inputs.map((name) => (name === "Time" ? time : inputs[name] ?? 1.0)));
  return kernel.base.map((entry, j) => {
    const { draw, parameters } = kernel.layout[j];
    const updated = { ...entry };
    for (const name of parameters) {
      const value = out[`d${draw}_${name}`];
      updated[name] = name === "points" ? [value.slice(0, 3), value.slice(3, 6)] : value;
    }
    return updated;
  });
}
