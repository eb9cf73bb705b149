// The gait panel: a slider per gait parameter the viewer lets a user change, in the protocol's
// units (model units, seconds, radians; angles shown in degrees).

const degree = Math.PI / 180;

// Each slider's range is in the protocol's units; `scale` turns a value into what is shown.
export function gaitSliders(height) {
  return [
    { name: 'velocity', label: 'Speed', min: 0.5, max: 2.0 * height, step: 0.05, unit: 'units/s', scale: 1 },
    { name: 'step_length', label: 'Step length', min: 0.1 * height, max: 0.8 * height, step: 0.01, unit: 'units', scale: 1 },
    { name: 'pelvic_rotation', label: 'Pelvic rotation', min: 0, max: 15 * degree, step: 0.25 * degree, unit: '°', scale: 1 / degree },
    { name: 'pelvic_tilt', label: 'Pelvic tilt', min: 0, max: 15 * degree, step: 0.25 * degree, unit: '°', scale: 1 / degree },
    { name: 'lateral_displacement', label: 'Lateral displacement', min: 0, max: 0.05 * height, step: 0.0005 * height, unit: 'units', scale: 1 },
    { name: 'stance_knee_flexion', label: 'Stance knee flexion', min: 0, max: 45 * degree, step: 0.5 * degree, unit: '°', scale: 1 / degree },
    { name: 'arm_swing', label: 'Arm swing', min: 0, max: 60 * degree, step: 0.5 * degree, unit: '°', scale: 1 / degree },
  ];
}

export class GaitPanel {
  // onChange(gait) runs when a slider is let go, with every slider's value.
  constructor(container, sliders, onChange) {
    this.inputs = new Map();
    this.accepted = {};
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
      input.addEventListener('change', () => onChange(this.gait()));
      row.append(name, value, input);
      container.append(row);
      this.inputs.set(slider.name, { input, show });
    }
  }

  gait() {
    const gait = {};
    for (const [name, { input }] of this.inputs) gait[name] = Number(input.value);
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
