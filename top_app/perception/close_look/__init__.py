"""The close look with the hand camera: from the hover, re-locate the object under the cup.

The hand camera has no depth, so each locator takes the object's plane from the first estimate
and its shape from what is known of the class (a coin's diameter, a card's or a box top's
size): a disc locator for round objects, a rectangle locator for rectangular faces.
"""

from top_app.perception.close_look.disc import SEARCH_M, DiscFix, locate_disc
from top_app.perception.close_look.rectangle import RectangleFix, locate_rectangle

__all__ = ["SEARCH_M", "DiscFix", "RectangleFix", "locate_disc", "locate_rectangle"]
