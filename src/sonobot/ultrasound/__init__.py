"""Simulated B-mode ultrasound and the mutual-information reward (paper Eq. 7-8).

* :class:`UltrasoundSimulator` -- image of the plane under the probe from the phantom's
  interior (convolution model: tissue-fixed speckle, PSF, attenuation, specular boundaries,
  shadows), coupling from the contact state and the normal force.
* :func:`template` / :func:`load_template` -- the target view, simulated or user-supplied.
* :class:`TemplateMatcher`, :func:`mutual_information` -- similarity to the template;
  :class:`TemplateBank`, :func:`yaw_bank` -- the best of several templates (over yaws).

Poses are 4x4 transforms of the probe frame (origin at the face centre, z away from the
tissue, x lateral) in the phantom frame, in metres.
"""

from sonobot.ultrasound.config import DEFAULT_ACOUSTICS, TISSUE_CLASSES, TissueAcoustics, UltrasoundConfig
from sonobot.ultrasound.similarity import (
    BankMatch,
    TemplateBank,
    TemplateMatcher,
    mutual_information,
    normalized_mutual_information,
    quantize,
)
from sonobot.ultrasound.simulator import (
    UltrasoundSimulator,
    check_pose,
    pose_matrix,
    probe_pose_on_surface,
    target_pose,
)
from sonobot.ultrasound.templates import TEMPLATE_FORCE_N, bank_yaws, load_template, pressed_pose, pressed_view, template, template_pose, yaw_bank

__all__ = [
    "BankMatch",
    "DEFAULT_ACOUSTICS",
    "TEMPLATE_FORCE_N",
    "TISSUE_CLASSES",
    "TemplateBank",
    "TemplateMatcher",
    "TissueAcoustics",
    "UltrasoundConfig",
    "UltrasoundSimulator",
    "bank_yaws",
    "check_pose",
    "load_template",
    "mutual_information",
    "normalized_mutual_information",
    "pose_matrix",
    "pressed_pose",
    "pressed_view",
    "probe_pose_on_surface",
    "quantize",
    "target_pose",
    "template",
    "template_pose",
    "yaw_bank",
]
