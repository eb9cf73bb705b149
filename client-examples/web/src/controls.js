// The gait panel: a slider per gait parameter the viewer lets a user change, in the protocol's
// units (model units, seconds, radians; angles shown in degrees).

const degree = Math.PI / 180;
// Formula 4.7 of the thesis ties step length to step frequency, step_length = 0.004 f H; no walk
// goes beyond 182 steps/min, and formula 4.11 leaves no double support from 181.75: the sliders'
// fastest walk, and longest step, of a humanoid of height H are at 180 steps/min.
const fastestStepFrequency = 180;
const stepLengthPerFrequency = 0.004;

// Each slider's range is in the protocol's units and within what the gait accepts; `scale` turns a
// value into what is shown. Speed and step length are tied by formula 4.6 and the thesis's 4.7:
// moving one moves the other, so a change sends the one that moved.
export function gaitSliders(height) {
  const longestStep = stepLengthPerFrequency * fastestStepFrequency * height;
  const fastest = (longestStep * fastestStepFrequency) / 60;
  return [
    { name: 'velocity', label: 'Speed', min: 0.02 * height, max: fastest, step: 0.01, unit: 'units/s', scale: 1, paced: true },
    { name: 'step_length', label: 'Step length', min: 0.05 * height, max: longestStep, step: 0.01, unit: 'units', scale: 1, paced: true },
    { name: 'step_width', label: 'Step width', min: 0, max: 0.25 * height, step: 0.001 * height, unit: 'units', scale: 1 },
    { name: 'pelvic_rotation', label: 'Pelvic rotation', min: 0, max: 15 * degree, step: 0.25 * degree, unit: '°', scale: 1 / degree },
    { name: 'pelvic_tilt', label: 'Pelvic tilt', min: 0, max: 15 * degree, step: 0.25 * degree, unit: '°', scale: 1 / degree },
    { name: 'lateral_displacement', label: 'Lateral displacement', min: 0, max: 0.05 * height, step: 0.0005 * height, unit: 'units', scale: 1 },
    { name: 'stance_knee_flexion', label: 'Stance knee flexion', min: 0, max: 45 * degree, step: 0.5 * degree, unit: '°', scale: 1 / degree },
    { name: 'arm_swing', label: 'Arm swing', min: 0, max: 60 * degree, step: 0.5 * degree, unit: '°', scale: 1 / degree },
  ];
}

// What a refusal means, in words for the person at the sliders.
export function refusalText(error) {
  if (error.code === 'limit_exceeded') return 'This walk has taken all the gait changes it may. Restart the walk to change it again.';
  if (/above the maximum of 182 steps\/min/.test(error.message)) {
    return 'That is faster than anyone walks: it would take more than 182 steps a minute. Slow down or lengthen the step.';
  }
  if (/double_support_time/.test(error.message)) {
    return 'At that many steps a minute the feet would never both be on the ground: that is a run, not a walk. Slow down a little.';
  }
  return `The server did not take that gait: ${error.message}.`;
}

export class GaitPanel {
  // onChange(gait) runs when a slider is let go, with the gait to ask for: every slider's value
  // but, of speed and step length, only the one last moved (formula 4.7 gives the other).
  constructor(container, sliders, onChange) {
    this.inputs = new Map();
    this.accepted = {};
    this.pacedBy = 'velocity';
    for (const slider of sliders) {
      const row = document.createElement('label');
      row.className = 'slider';
      const name = document.createElement('span');
      name.textContent = slider.label;
      const value = document.createElement('output');
      const input = document.createElement('input');
      Object.assign(input, { type: 'range', min: slider.min, max: slider.max, step: slider.step });
      input.dataset.gait = slider.name;
      const show = () => {
        value.textContent = `${(Number(input.value) * slider.scale).toFixed(2)} ${slider.unit}`;
      };
      input.addEventListener('input', show);
      input.addEventListener('change', () => {
        if (slider.paced) this.pacedBy = slider.name;
        onChange(this.gait());
      });
      row.append(name, value, input);
      container.append(row);
      this.inputs.set(slider.name, { input, show, paced: Boolean(slider.paced) });
    }
  }

  // The gait of the sliders; of the paced ones (speed, step length) only the one last moved.
  gait() {
    const gait = {};
    for (const [name, { input, paced }] of this.inputs) {
      if (paced && name !== this.pacedBy) continue;
      gait[name] = Number(input.value);
    }
    return gait;
  }

  // Shows a gait the server resolved and accepted; revert() goes back to it.
  accept(resolved) {
    for (const [name, { input, show }] of this.inputs) {
      if (resolved[name] === undefined) continue;
      input.value = resolved[name];
      this.accepted[name] = resolved[name];
      show();
    }
  }

  revert() {
    this.accept(this.accepted);
  }
}
