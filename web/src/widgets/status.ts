// The header: role and control (take / release), ★ bandwidth (the server's
// `stats` and the page's own count of bytes received) and the emergency STOP,
// which is never disabled and sends `stop` whatever the role.
import { type Context, inControl } from '../context';
import { byTestId, h } from '../dom';

function kb(bytes: number): string {
  return bytes < 1024 ? `${bytes} B` : bytes < 1048576 ? `${(bytes / 1024).toFixed(1)} KiB` : `${(bytes / 1048576).toFixed(2)} MiB`;
}

export function statusWidgets(ctx: Context): void {
  const stop = byTestId('stop') as HTMLButtonElement;
  const sendStop = () => { ctx.client.send({ type: 'stop' }); ctx.log('STOP sent'); };
  stop.addEventListener('click', sendStop);
  // Escape anywhere on the page is the same emergency stop.
  window.addEventListener('keydown', (e) => { if (e.key === 'Escape') sendStop(); });

  const role = h('span', { class: 'role', testid: 'role' }, 'connecting…');
  const take = h('button', { testid: 'take-control' }, 'Take control');
  const release = h('button', { testid: 'release-control' }, 'Release control');
  take.addEventListener('click', () => ctx.client.send({ type: 'take_control' }));
  release.addEventListener('click', () => ctx.client.send({ type: 'release_control' }));
  byTestId('control').append(role, take, release);
  const renderRole = () => {
    const me = ctx.state.welcome?.client, pilot = ctx.state.control;
    const mine = inControl(ctx.state);
    role.textContent = !ctx.state.welcome ? 'connecting…'
      : mine ? `pilot (client ${me}, in control)`
      : `viewer (client ${me}; ${pilot === null ? 'nobody in control' : `client ${pilot} in control`})`;
    role.className = `role ${mine ? 'pilot' : 'viewer'}`;
    take.disabled = mine || pilot !== null;
    release.disabled = !mine;
    // What only the pilot in control may do is disabled for a viewer (widget
    // E's execute and undo follow inControl themselves); STOP never is.
    for (const el of document.querySelectorAll<HTMLButtonElement>('[data-pilot-only]')) el.disabled = !mine;
  };
  ctx.listen((what) => { if (what === 'control') renderRole(); });
  renderRole();

  const server = { bytesOut: 0, perSecond: 0 };
  const bw = byTestId('bandwidth');
  const renderBandwidth = () => {
    const c = ctx.client;
    bw.textContent = `↓ ${kb(c.bytesPerSecond())}/s (server ${kb(server.perSecond)}/s) · ` +
      `total ↓ ${kb(c.bytesIn)} (server sent ${kb(server.bytesOut)}) ↑ ${kb(c.bytesOut)} · ${c.messagesIn} msgs`;
  };
  ctx.client.on('stats', (m) => { server.bytesOut = m.bytes_out; server.perSecond = m.bytes_per_s; renderBandwidth(); });
  setInterval(renderBandwidth, 1000);
}
