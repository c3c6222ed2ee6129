"""``controller: !Passive {}``: no rotors, no tendons; the vehicle falls under gravity and contact."""

import dataclasses

from smors_drake.variants.base import ControllerVariant, register_controller


@register_controller
@dataclasses.dataclass
class Passive(ControllerVariant):
    """No actuation (the drop)."""

    needs_reference = False

    def add_to_builder(self, builder, ctx, reference_port):
        return None

    def figures(self, result, metrics, out):
        from smors_drake.plots.run import passive_run_figure

        path = out / "response.png"
        passive_run_figure(result, path)
        return [(path, "Hub height, segment curvatures and the residuals of the PCC constraints over time.")]
